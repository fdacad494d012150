#!/usr/bin/env python3
"""Image error metrics against references, the same definitions as engine/image/Metrics.h, plus mean FLIP.

All metrics take HxWx3 (or HxWxC, the first three channels are used) float arrays and an optional boolean HxW
mask (True = counted). Pixels are weighted equally and channels averaged.

    rmse(t, r)          sqrt(mean((t - r)^2))                       radiance units
    relmse(t, r)        mean((t - r)^2 / (r^2 + 0.01))              as the C++ relMse (epsilon 0.01)
    energy_ratio(t, r)  sum(t) / sum(r)                             1 = no energy lost or gained
    luminance(a)        0.2126 R + 0.7152 G + 0.0722 B (Rec. 709)   HxW
    flip_mean(t, r)     mean FLIP error (HDR by default, or LDR)    via NVIDIA's flip-evaluator package
    flip_eval(t, r)     (mean FLIP, per-pixel error map)
    block_relmse(t, r, k)  relmse(block_mean(t, k), block_mean(r, k)): both images averaged over non-overlapping
                        k x k pixel blocks first (k = 4: the media comparison), so pixel noise and edge aliasing
                        that cancel within a block do not count (mask=: the blocks holding a masked pixel)

read_exr_layer(path, layer) returns a layer as an HxWx3 float32 array ("" = the default layer R,G,B).
FLIP's own EXR reader corrupts rows of EXR files written by Mitsuba, so flip_eval always passes numpy arrays.
As a command: scripts/metrics.py TEST.exr REFERENCE.exr [--layer L] [--reference-layer L] [--no-flip] (JSON).
"""
from __future__ import annotations

if __name__ == "__main__":
    from mltools.bootstrap import require
    require(__name__, "numpy", "OpenEXR", "flip_evaluator")

import numpy as np  # noqa: E402

RELMSE_EPSILON = 0.01


def _rgb(a):
    a = np.asarray(a, np.float64)
    if a.ndim == 2:
        a = a[..., None].repeat(3, axis=2)
    return a[..., :3]


def _pair(test, reference, mask):
    t, r = _rgb(test), _rgb(reference)
    if t.shape != r.shape:
        raise ValueError(f"image sizes differ: {t.shape} vs {r.shape}")
    if mask is not None:
        mask = np.asarray(mask, bool)
        if mask.shape != t.shape[:2]:
            raise ValueError(f"mask size {mask.shape} differs from image size {t.shape[:2]}")
        t, r = t[mask], r[mask]
    return t, r


def luminance(a):
    """HxWx3 linear RGB -> HxW Rec. 709 luminance (0.2126 R + 0.7152 G + 0.0722 B)."""
    a = _rgb(a)
    return a[..., 0] * 0.2126 + a[..., 1] * 0.7152 + a[..., 2] * 0.0722


def rmse(test, reference, mask=None):
    t, r = _pair(test, reference, mask)
    return float(np.sqrt(np.mean((t - r) ** 2))) if t.size else 0.0


def relmse(test, reference, mask=None, epsilon=RELMSE_EPSILON):
    t, r = _pair(test, reference, mask)
    return float(np.mean((t - r) ** 2 / (r ** 2 + epsilon))) if t.size else 0.0


def energy_ratio(test, reference, mask=None):
    t, r = _pair(test, reference, mask)
    st, sr = float(t.sum()), float(r.sum())
    if sr == 0.0:
        return 1.0 if st == 0.0 else float("inf")
    return st / sr


def block_mean(a, k=4):
    """HxWxC (or HxW) -> (H//k)x(W//k)xC: the mean of every non-overlapping k x k pixel block (a last partial row or
    column of blocks is left out)."""
    a = np.asarray(a, np.float64)
    h, w = a.shape[0] // k * k, a.shape[1] // k * k
    if h == 0 or w == 0:
        raise ValueError(f"image {a.shape[1]}x{a.shape[0]} is smaller than one {k}x{k} block")
    a = a[:h, :w]
    return a.reshape(h // k, k, w // k, k, *a.shape[2:]).mean(axis=(1, 3))


def block_relmse(test, reference, k=4, epsilon=RELMSE_EPSILON, mask=None):
    """relMSE of the k x k block means: mean over blocks and channels of (T_b - R_b)^2 / (R_b^2 + epsilon), T_b and
    R_b the mean radiance of block b in each image. With a pixel mask (HxW bool), over the blocks that hold at least
    one masked pixel (every pixel of such a block is averaged)."""
    t, r = _pair(test, reference, None)
    bmask = None
    if mask is not None:
        mask = np.asarray(mask, bool)
        if mask.shape != t.shape[:2]:
            raise ValueError(f"mask size {mask.shape} differs from image size {t.shape[:2]}")
        bmask = block_mean(mask, k) > 0
    return relmse(block_mean(t, k), block_mean(r, k), bmask, epsilon)


def max_abs_diff(test, reference, mask=None):
    t, r = _pair(test, reference, mask)
    return float(np.abs(t - r).max()) if t.size else 0.0


def flip_eval(test, reference, hdr=True, ppd=None):
    """(mean FLIP error, per-pixel HxW error map) of test against reference (linear RGB arrays). HDR-FLIP by default;
    hdr=False applies LDR-FLIP to the images clamped to [0, 1] and sRGB-encoded."""
    import flip_evaluator as flip
    t = np.ascontiguousarray(_rgb(test), np.float32)
    r = np.ascontiguousarray(_rgb(reference), np.float32)
    if not hdr:
        t, r = _srgb_encode(t), _srgb_encode(r)
    params = {} if ppd is None else {"ppd": float(ppd)}
    err_map, mean, _ = flip.evaluate(r, t, "HDR" if hdr else "LDR", inputsRGB=not hdr, applyMagma=False,
                                     computeMeanError=True, parameters=params)
    err_map = np.asarray(err_map)
    if err_map.ndim == 3:
        err_map = err_map[..., 0]
    return float(mean), err_map


def flip_mean(test, reference, mask=None, hdr=True, ppd=None):
    """Mean FLIP error of test against reference (flip_eval); with a mask, the mean over the masked pixels."""
    mean, err_map = flip_eval(test, reference, hdr, ppd)
    if mask is not None:
        return float(err_map[np.asarray(mask, bool)].mean())
    return mean


def _srgb_encode(x):
    x = np.clip(x, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055).astype(np.float32)


def read_exr_layer(path, layer=""):
    """The layer `layer` of an EXR file as HxWx3 float32 (channels <layer>.R/G/B or .X/Y/Z, or R/G/B when layer
    is ""). A one-channel layer (e.g. depth.Z) is returned as HxW. Falls back to the default layer when the named layer is
    missing and the file has only the default layer (as the C++ reader does for single-layer files)."""
    import OpenEXR
    with OpenEXR.File(str(path), separate_channels=True) as f:
        ch = f.parts[0].channels
        names = list(ch.keys())
        prefix = f"{layer}." if layer else ""

        def get(c):
            return np.asarray(ch[prefix + c].pixels, np.float32)

        for triple in ("RGB", "XYZ"):
            if all(prefix + c in ch for c in triple):
                return np.stack([get(c) for c in triple], axis=-1)
        own = [n for n in names if n.startswith(prefix) and "." not in n[len(prefix):]]
        if layer and len(own) == 1:
            return np.asarray(ch[own[0]].pixels, np.float32)
        if layer and all(c in ch for c in "RGB") and not any("." in n for n in names):
            return np.stack([np.asarray(ch[c].pixels, np.float32) for c in "RGB"], axis=-1)
        raise KeyError(f"{path}: no layer {layer!r} (channels: {', '.join(sorted(names))})")


def all_metrics(test, reference, mask=None, flip=True):
    out = {"rmse": rmse(test, reference, mask), "relmse": relmse(test, reference, mask),
           "energy_ratio": energy_ratio(test, reference, mask), "maxabs": max_abs_diff(test, reference, mask)}
    if flip:
        out["flip_hdr"] = flip_mean(test, reference, mask, hdr=True)
        out["flip_ldr"] = flip_mean(test, reference, mask, hdr=False)
    return out


if __name__ == "__main__":
    import argparse
    import json
    ap = argparse.ArgumentParser(description="metrics of TEST against REFERENCE (EXR layers)")
    ap.add_argument("test")
    ap.add_argument("reference")
    ap.add_argument("--layer", default="")
    ap.add_argument("--reference-layer")
    ap.add_argument("--no-flip", action="store_true")
    a = ap.parse_args()
    t = read_exr_layer(a.test, a.layer)
    r = read_exr_layer(a.reference, a.layer if a.reference_layer is None else a.reference_layer)
    print(json.dumps(all_metrics(t, r, flip=not a.no_flip), indent=2))
