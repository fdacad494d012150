#!/usr/bin/env python3
"""Speed against error: run capture scripts, compare every frame with the stored Mitsuba references, write a report.

    build/venv/bin/python scripts/report.py CAPTURE.json [CAPTURE.json ...] -o DIR
                                            [--references tests/reference] [--exe build/app/manylights]

For each capture script, `manylights capture CAPTURE.json -o <tmp>` renders the frames (exr + stats, with the timing
warm-up and timed frames of the script, so the GPU times are medians). Every frame is compared with the reference of
its scene (scene file stem -> <references>/<stem>.<depth>.exr), so frames must use the scene's default camera and the
reference size (references.json, 128x128 for the shipped scenes). Two comparisons per frame, and a third one for the
frames whose layers include `indirect`:

    direct   our `direct` + `emission` layers (emission seen directly + spot lights)  vs  reference `direct`
    full     our `combined` layer                                                   vs  reference `full`
    indirect our `indirect` layer (light reflected at least once, from VPLs)         vs  reference `indirect`

each over the whole image and over a mask of concave corners/edges (where walls meet: pixels whose 5x5 neighbourhood
holds a surface point within a short distance whose normal differs by more than 45 degrees and which faces it).
Metrics: scripts/metrics.py (RMSE, relMSE with epsilon 0.01, energy ratio) and mean FLIP (LDR and HDR).

DIR gets report.md, results.csv (one row per frame x comparison), plots (time against error per swept setting, one
line per technique) and strips/ (ours | reference | FLIP error map, per frame), and capture/<capture>/ with
capture.json, timings.csv and the per-frame stats (the EXRs are deleted unless --keep-exr). Everything is written to a
temporary folder next to DIR and renamed at the end: a failure leaves DIR as it was.

A frame's technique is the part of its frame name before "__" (e.g. a frame "vpl__front"), looked up in TECHNIQUES
for a readable name; a name without "__" is the baseline technique "direct + shadow maps".

Exit status: 0 success, 1 runtime failure (the renderer or a library failed), 2 bad input (named in one line).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

from mltools.bootstrap import require
require(__name__, "numpy", "OpenEXR", "flip_evaluator", "matplotlib", "PIL")

import numpy as np  # noqa: E402

import metrics  # noqa: E402
from mltools import DEFAULT_EXE, ROOT  # noqa: E402
from mltools.errors import BadInput, run_guarded  # noqa: E402
from mltools.folders import replace_folder  # noqa: E402
from mltools.inputs import load_json  # noqa: E402
from mltools.runner import capture, check_exe, script_command  # noqa: E402
from mltools.tables import fmt as table_fmt, markdown_table, text_table  # noqa: E402
from mltools.tables import write_csv as write_csv_table  # noqa: E402

DEFAULT_TECHNIQUE = "direct + shadow maps"
# Frame-name prefix (before "__") -> technique name shown in the report. Add an entry when a technique lands;
# an unknown prefix is shown as it is.
TECHNIQUES = {
    "direct": DEFAULT_TECHNIQUE,
    "vpl": "VPLs, exact shadow maps",
    "ssbc": "VPLs + screen-space bias compensation",
}
COMPARISONS = [
    # name, our layers summed, reference depth, what it measures
    ("direct", ("direct", "emission", "emitter_direct"), "direct",
     "direct (spot lights) + emitter_direct + seen emission vs reference direct"),
    ("full", ("combined",), "full", "combined vs reference full (all bounces)"),
    ("indirect", ("indirect",), "indirect", "indirect vs reference indirect (full - direct)"),
    ("indirect+comp", ("indirect", "compensation"), "indirect",
     "bounded indirect + bias compensation vs reference indirect"),
]
NEEDED_LAYERS = ("combined", "direct", "emitter_direct", "emission", "normal", "depth")
# Comparisons made only for frames that have all their layers (the others are made for every frame).
OPTIONAL_COMPARISONS = {"indirect", "indirect+comp"}
CORNER_ANGLE_DEG = 45.0
CORNER_RADIUS_PX = 2            # 5x5 neighbourhood
CORNER_MAX_DISTANCE = 0.06      # x view depth: farther neighbours are occlusion boundaries, not corners


# ------------------------------------------------------------------------------------------------------------ input

def technique_of(frame_name: str) -> str:
    if "__" not in frame_name:
        return DEFAULT_TECHNIQUE
    prefix = frame_name.split("__", 1)[0]
    return TECHNIQUES.get(prefix, prefix)


def comparisons_for(layers) -> list:
    """The comparisons made for a frame with these layers: every one not optional, and the optional ones whose
    layers the frame has."""
    return [c for c in COMPARISONS if c[0] not in OPTIONAL_COMPARISONS or all(l in layers for l in c[1])]


def check_capture(path: Path, refs: Path, ref_index: dict) -> dict:
    """Validates what the report needs before anything is rendered; returns the capture's description."""
    cap = load_json(path, "capture script")
    if not isinstance(cap, dict) or not isinstance(cap.get("scene"), str):
        raise BadInput(f"{path}: /scene: expected the scene file name")
    scene = (path.parent / cap["scene"]).resolve()
    stem = scene.stem
    if not scene.is_file():
        raise BadInput(f"{path}: /scene: scene file not found: {scene}")
    for depth in ("direct", "full"):
        ref = refs / f"{stem}.{depth}.exr"
        if not ref.is_file():
            raise BadInput(f"{path}: no reference for scene {stem}: {ref} not found")
    info = ref_index.get(stem)
    if info is None:
        raise BadInput(f"{refs / 'references.json'}: no entry for scene {stem}")
    ref_size = [int(v) for v in str(info.get("size", "")).split("x")]
    outputs = cap.get("outputs", ["exr", "png"])
    layers = cap.get("layers", [])
    frames = cap.get("frames")
    if not isinstance(frames, list) or not frames:
        raise BadInput(f"{path}: /frames: a capture needs at least one frame")
    size = (cap.get("settings") or {}).get("render.size")
    depths = {"direct", "full"}
    for i, fr in enumerate(frames):
        name = fr.get("name", f"frame{i}") if isinstance(fr, dict) else f"frame{i}"
        where = f"{path}: /frames/{i} ({name})"
        if not isinstance(fr, dict):
            raise BadInput(f"{where}: expected an object")
        if "camera" in fr:
            raise BadInput(f"{where}: the report needs the scene's default camera (the reference's); remove 'camera'")
        fo, fl = fr.get("outputs", outputs), fr.get("layers", layers)
        for o in ("exr", "stats"):
            if o not in fo:
                raise BadInput(f"{where}: the report needs output '{o}' (outputs: {fo})")
        missing = [l for l in NEEDED_LAYERS if l not in fl]
        if missing:
            raise BadInput(f"{where}: the report needs layers {', '.join(missing)} (layers: {fl})")
        depths |= {c[2] for c in comparisons_for(fl)}
        fsize = (fr.get("settings") or {}).get("render.size", size)
        if fsize is not None and list(fsize) != ref_size:
            raise BadInput(f"{where}: render.size {fsize} differs from the reference size {ref_size[0]}x{ref_size[1]}")
    if "render.size" in (cap.get("sweep") or {}):
        raise BadInput(f"{path}: /sweep/render.size: the report needs the reference size {info['size']}")
    for depth in sorted(depths - {"direct", "full"}):
        ref = refs / f"{stem}.{depth}.exr"
        if not ref.is_file():
            raise BadInput(f"{path}: frames with the layers of the '{depth}' comparison need a reference: {ref} "
                           "not found")
    timing = cap.get("timing") or {}
    return {"path": path, "scene": scene, "stem": stem, "ref_size": ref_size, "info": info,
            "timing": timing}


# ------------------------------------------------------------------------------------------------- corner mask

def corner_mask(normal: np.ndarray, depth: np.ndarray, camera: dict) -> np.ndarray:
    """Pixels near concave corners/edges: a neighbour within CORNER_RADIUS_PX whose normal differs by more than
    CORNER_ANGLE_DEG, which lies in front of this pixel's surface (and this one in front of the neighbour's: the two
    surfaces face each other) and within CORNER_MAX_DISTANCE x depth (so occlusion boundaries are not corners)."""
    h, w = depth.shape
    pos = np.asarray(camera["position"], np.float64)
    fwd = np.asarray(camera["target"], np.float64) - pos
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, np.asarray(camera.get("up", [0, 1, 0]), np.float64))
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    t = math.tan(math.radians(camera["fov_y_deg"]) / 2)
    sx = ((np.arange(w) + 0.5) / w * 2 - 1) * t * (w / h)
    sy = (1 - (np.arange(h) + 0.5) / h * 2) * t
    d = depth.astype(np.float64)[..., None]
    p = d * (fwd + sx[None, :, None] * right + sy[:, None, None] * up)       # relative to the camera
    n = normal.astype(np.float64)
    n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12)
    valid = depth > 0
    cos_max = math.cos(math.radians(CORNER_ANGLE_DEG))
    r = CORNER_RADIUS_PX
    pad = lambda a, v: np.pad(a, [(r, r), (r, r)] + [(0, 0)] * (a.ndim - 2), constant_values=v)  # noqa: E731
    pp, nn, vv = pad(p, 0.0), pad(n, 0.0), pad(valid, False)
    mask = np.zeros((h, w), bool)
    tol = 1e-4 * depth
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            if dx == 0 and dy == 0:
                continue
            q = pp[r + dy:r + dy + h, r + dx:r + dx + w]
            nq = nn[r + dy:r + dy + h, r + dx:r + dx + w]
            vq = vv[r + dy:r + dy + h, r + dx:r + dx + w]
            delta = q - p
            hit = (vq & valid & (np.sum(n * nq, -1) < cos_max)
                   & (np.sum(delta * n, -1) > -tol) & (np.sum(-delta * nq, -1) > -tol)
                   & (np.linalg.norm(delta, axis=-1) < CORNER_MAX_DISTANCE * depth))
            mask |= hit
    return mask


# ------------------------------------------------------------------------------------------------------ metrics

def compare(ours, ref, mask):
    flip_ldr, map_ldr = metrics.flip_eval(ours, ref, hdr=False)
    flip_hdr, map_hdr = metrics.flip_eval(ours, ref, hdr=True)
    out = {"rmse": metrics.rmse(ours, ref), "relmse": metrics.relmse(ours, ref),
           "flip_ldr": flip_ldr, "flip_hdr": flip_hdr, "energy_ratio": metrics.energy_ratio(ours, ref),
           "corner_pixels": int(mask.sum())}
    if mask.any():
        out.update({"corner_rmse": metrics.rmse(ours, ref, mask), "corner_relmse": metrics.relmse(ours, ref, mask),
                    "corner_flip_ldr": float(map_ldr[mask].mean()), "corner_flip_hdr": float(map_hdr[mask].mean()),
                    "corner_energy_ratio": metrics.energy_ratio(ours, ref, mask)})
    else:
        out.update({k: float("nan") for k in ("corner_rmse", "corner_relmse", "corner_flip_ldr", "corner_flip_hdr",
                                              "corner_energy_ratio")})
    return out, map_ldr


# ------------------------------------------------------------------------------------------------------- images

def to_display(linear):
    return (metrics._srgb_encode(np.asarray(linear[..., :3], np.float32)) * 255 + 0.5).astype(np.uint8)


def flip_colours(err):
    import matplotlib
    return (matplotlib.colormaps["magma"](np.clip(err, 0, 1))[..., :3] * 255 + 0.5).astype(np.uint8)


def save_png(path: Path, rgb: np.ndarray):
    from PIL import Image  # matplotlib's own dependency
    Image.fromarray(np.ascontiguousarray(rgb, np.uint8), "RGB").save(str(path), "PNG", optimize=True)


def strip(rows, gap=2):
    """rows: list of lists of HxWx3 uint8 images -> one image with white gaps."""
    h, w = rows[0][0].shape[:2]
    cols = max(len(r) for r in rows)
    out = np.full((len(rows) * h + (len(rows) - 1) * gap, cols * w + (cols - 1) * gap, 3), 255, np.uint8)
    for i, row in enumerate(rows):
        for j, im in enumerate(row):
            out[i * (h + gap):i * (h + gap) + h, j * (w + gap):j * (w + gap) + w] = im
    return out


def safe_name(s: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in s.replace("=", "-"))


# -------------------------------------------------------------------------------------------------------- plots

def sweep_order(v):
    """Sort key of a swept value: numbers by value, the string "inf" (an unbounded float setting) after them, other
    strings after those."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return (1, math.inf, str(v)) if v != "inf" else (0, math.inf, "")
    return (0, float(v), "")


def plot_sweeps(rows, out_dir: Path):
    """One figure per swept setting: GPU frame time (x) against relMSE and mean LDR-FLIP (y), one row per comparison;
    one colour per technique, one line per value of the other swept settings (and scene), points labelled with
    the swept value. Returns [(key, file name)]."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    keys = sorted({k for r in rows for k in r["sweep"]})
    techniques = sorted({r["technique"] for r in rows})
    colours = {t: plt.get_cmap("tab10")(i % 10) for i, t in enumerate(techniques)}
    styles = ["-", "--", ":", "-."]
    markers = ["o", "s", "^", "D", "v", "P", "X"]
    comps = [c for c in COMPARISONS if any(r["comparison"] == c[0] for r in rows)]
    files = []
    for key in keys:
        fig, axes = plt.subplots(len(comps), 2, figsize=(10, 3.75 * len(comps)), constrained_layout=True,
                                 squeeze=False)
        for ci, (comp, *_rest) in enumerate(comps):
            sel = [r for r in rows if r["comparison"] == comp and key in r["sweep"]]
            groups = {}
            for r in sel:
                others = tuple((k, r["sweep"][k]) for k in sorted(r["sweep"]) if k != key)
                groups.setdefault((r["technique"], r["scene"], others), []).append(r)
            scenes = {g[1] for g in groups}
            for gi, ((tech, scene, others), pts) in enumerate(sorted(groups.items(), key=lambda kv: str(kv[0]))):
                pts.sort(key=lambda r: sweep_order(r["sweep"][key]))
                label = tech + (f" ({scene})" if len(scenes) > 1 else "")
                if others:
                    label += ", " + ", ".join(f"{k.split('.')[-1]}={v}" for k, v in others)
                for mi, (metric, title) in enumerate((("relmse", "relMSE"), ("flip_ldr", "mean FLIP (LDR)"))):
                    ax = axes[ci][mi]
                    x = [r["gpu_total_ms"] for r in pts]
                    y = [r[metric] for r in pts]
                    ax.plot(x, y, styles[gi % len(styles)], marker=markers[gi % len(markers)],
                            color=colours[tech], label=label, ms=5, alpha=0.85)
                    for xi, yi, r in zip(x, y, pts):
                        ax.annotate(str(r["sweep"][key]), (xi, yi), textcoords="offset points", xytext=(4, 3),
                                    fontsize=7)
                    ax.set_title(f"{comp}: {title}")
                    ax.set_xlabel("median GPU frame time (ms, llvmpipe: compare ratios)")
                    ax.set_ylabel(title)
                    ax.set_xscale("log")
                    if metric == "relmse":
                        ax.set_yscale("log")
                    ax.grid(True, which="both", alpha=0.3)
        axes[0][0].legend(fontsize=7)
        fig.suptitle(f"time against error, sweeping {key} (point labels: its value)")
        name = f"time_vs_error__{safe_name(key)}.png"
        fig.savefig(out_dir / name, dpi=72)
        plt.close(fig)
        files.append((key, name))
    return files


# ------------------------------------------------------------------------------------------------------- report

def fmt(v, kind="e"):
    """A report cell: "e" scientific, "ms" 2 decimals, "f" 3 decimals (mltools.tables.fmt)."""
    return table_fmt(v, 2, "f") if kind == "ms" else table_fmt(v, 3, "e" if kind == "e" else "f")


def table_rows(rows):
    header = ["configuration", "technique", "vs ref", "GPU ms", "× base", "RMSE", "relMSE", "FLIP LDR", "FLIP HDR",
              "energy", "corner relMSE", "corner FLIP LDR", "corner energy"]
    body = []
    for r in rows:
        body.append([r["configuration"], r["technique"], r["comparison"], fmt(r["gpu_total_ms"], "ms"),
                     fmt(r["time_ratio"], "f"), fmt(r["rmse"]), fmt(r["relmse"]), fmt(r["flip_ldr"], "f"),
                     fmt(r["flip_hdr"], "f"), fmt(r["energy_ratio"], "f"), fmt(r["corner_relmse"]),
                     fmt(r["corner_flip_ldr"], "f"), fmt(r["corner_energy_ratio"], "f")])
    return header, body


def command_line(argv):
    return script_command("report.py", argv)


def run(args, argv):
    refs = Path(args.references)
    ref_index = load_json(refs / "references.json", "reference index")
    check_exe(args.exe)
    caps = [check_capture(Path(c), refs, ref_index) for c in args.captures]
    stems = [Path(c).stem for c in args.captures]
    if len(set(stems)) != len(stems):
        raise BadInput("two capture scripts have the same file name: " + ", ".join(args.captures))
    return replace_folder(args.output, lambda tmp: build(args, argv, caps, tmp))


def build(args, argv, caps, tmp: Path):
    (tmp / "strips").mkdir()
    rows, frames_seen, machine, masks = [], [], None, {}
    for cap in caps:
        cdir = tmp / "capture" / cap["path"].stem
        cdir.parent.mkdir(exist_ok=True)
        summary = capture(args.exe, cap["path"], cdir, f"manylights capture {cap['path']}")
        scene_json = json.loads(cap["scene"].read_text())
        camera = scene_json["camera"]
        refs = {}
        for _comp, _layers, d, _what in COMPARISONS:
            f = Path(args.references) / f"{cap['stem']}.{d}.exr"
            if f.is_file():
                refs[d] = metrics.read_exr_layer(f, d)
        # Times are shown against the fastest configuration of the capture (the first one can be slowed by a cold
        # start).
        base_ms = min(fr["gpu_total_ms"] for fr in summary["frames"]) or 1.0
        for fr in summary["frames"]:
            stats = json.loads((cdir / fr["files"]["stats"]).read_text())
            if machine is None:
                machine = stats.get("gl", {})
            if list(stats["resolution"]) != cap["ref_size"]:
                raise BadInput(f"{cap['path']}: frame {fr['name']}: {stats['resolution'][0]}x{stats['resolution'][1]}"
                               f" differs from the reference size {cap['info']['size']}")
            exr = cdir / fr["files"]["exr"]
            comps = comparisons_for(exr_layer_names(exr))
            wanted = list(NEEDED_LAYERS) + [l for c in comps for l in c[1] if l not in NEEDED_LAYERS]
            layers = {l: metrics.read_exr_layer(exr, l) for l in wanted}
            mask = corner_mask(layers["normal"], layers["depth"], camera)
            emissive = bool(np.any(layers["emission"] > 0))
            config = f"{cap['stem']}/{fr['name']}"
            technique = technique_of(fr["frame"])
            images = []
            for comp, our_layers, depth, _what in comps:
                ours = sum(layers[l][..., :3].astype(np.float64) for l in our_layers)
                ref = refs[depth]
                if ref.shape[:2] != ours.shape[:2]:
                    raise BadInput(f"{cap['path']}: frame {fr['name']}: size {ours.shape[1]}x{ours.shape[0]} differs"
                                   f" from the reference {ref.shape[1]}x{ref.shape[0]}")
                m, flip_map = compare(ours, ref, mask)
                rows.append({"configuration": config, "scene": cap["stem"], "frame": fr["frame"],
                             "name": fr["name"], "technique": technique, "sweep": fr.get("sweep", {}),
                             "comparison": comp, "reference": f"{cap['stem']}.{depth}.exr",
                             "gpu_total_ms": fr["gpu_total_ms"], "time_ratio": fr["gpu_total_ms"] / base_ms,
                             "gpu_ms": fr["gpu_ms"], "emissive": emissive, **m})
                images.append([to_display(ours), to_display(ref), flip_colours(flip_map)])
            sname = safe_name(config.replace("/", "__")) + ".png"
            save_png(tmp / "strips" / sname, strip(images))
            frames_seen.append((config, sname, emissive, int(mask.sum())))
            if cap["stem"] not in masks:
                # The corner mask (blue) over our combined image; the same for every frame of a scene's camera.
                over = images[1][0].copy()
                over[mask] = (0.45 * over[mask] + 0.55 * np.array([0, 190, 255])).astype(np.uint8)
                masks[cap["stem"]] = (f"corners__{safe_name(cap['stem'])}.png", int(mask.sum()))
                save_png(tmp / "strips" / masks[cap["stem"]][0], over)
        if not args.keep_exr:
            for f in cdir.glob("*.exr"):
                f.unlink()

    plots = plot_sweeps(rows, tmp)
    write_csv(rows, tmp / "results.csv")
    header, body = table_rows(rows)
    print(text_table(header, body))
    write_markdown(args, argv, caps, rows, frames_seen, masks, plots, machine or {}, header, body,
                   tmp / "report.md")


def exr_layer_names(path: Path) -> set:
    """The layer names of an EXR file (channel-name prefixes before the last '.')."""
    import OpenEXR
    with OpenEXR.File(str(path), separate_channels=True) as f:
        return {n.rsplit(".", 1)[0] for n in f.parts[0].channels if "." in n}


def write_csv(rows, path):
    keys = sorted({k for r in rows for k in r["sweep"]})
    passes = []
    for r in rows:
        for p in r["gpu_ms"]:
            if p not in passes:
                passes.append(p)
    metric_cols = ["rmse", "relmse", "flip_ldr", "flip_hdr", "energy_ratio", "corner_pixels", "corner_rmse",
                   "corner_relmse", "corner_flip_ldr", "corner_flip_hdr", "corner_energy_ratio"]
    cols = (["configuration", "scene", "frame", "technique"] + keys + ["comparison", "reference", "gpu_total_ms",
            "time_ratio"] + [f"gpu_ms.{p}" for p in passes] + metric_cols + ["emissive_surfaces"])

    def as_is(v):   # sweep values: written as they are (every digit), absent ones empty
        return repr(v) if isinstance(v, float) else v

    def number(v):  # metrics: NaN (no corner pixels) empty
        return None if isinstance(v, float) and math.isnan(v) else v

    body = [[r["configuration"], r["scene"], r["frame"], r["technique"]]
            + [as_is(r["sweep"].get(k, "")) for k in keys]
            + [r["comparison"], r["reference"], float(r["gpu_total_ms"]), float(r["time_ratio"])]
            + [float(r["gpu_ms"][p]) if p in r["gpu_ms"] else None for p in passes]
            + [number(r[c]) for c in metric_cols] + [int(r["emissive"])] for r in rows]
    write_csv_table(path, cols, body)


def write_markdown(args, argv, caps, rows, frames_seen, masks, plots, gl, header, body, path):
    cmd = command_line(argv)
    L = []
    L.append("# Speed against error: manylights against the Mitsuba references\n")
    L.append("Made with one command, from the repository root:\n")
    L.append(f"```sh\n{cmd}\n```\n")
    L.append("How to read it (every column, the metrics, the plots): README.md, section *Speed against error: the "
             "report*.\n")
    has_indirect = any(r["comparison"] == "indirect" for r in rows)
    comp_names = [c[0] for c in COMPARISONS if any(r["comparison"] == c[0] for r in rows)]
    rows_text = ", ".join(f"`{c}`" for c in comp_names)
    cpu = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    L.append("## How the numbers were made\n")
    L.append(f"- **Machine**: GL renderer `{gl.get('renderer', '?')}`, OpenGL `{gl.get('version', '?')}`, platform "
             f"`{gl.get('platform', '?')}`; CPU {cpu or '?'} × {os.cpu_count()} (as seen by the report).")
    timing = caps[0]["timing"]
    llvmpipe = "llvmpipe" in gl.get("renderer", "") or "softpipe" in gl.get("renderer", "")
    L.append(f"- **Times** are the **median** GPU milliseconds (GL timer queries) over {timing.get('frames', '?')} "
             f"timed frames after {timing.get('warmup', '?')} warm-up frame(s) per configuration (the capture "
             "scripts' `timing`). `GPU ms` is the whole frame, the per-pass table splits it."
             + (" The renderer is **llvmpipe** (Mesa's CPU rasteriser): absolute times say nothing about a GPU; "
                "read only **ratios within this run** (`× base`: against the fastest configuration of the same "
                "capture)." if llvmpipe else " Compare ratios within one run."))
    L.append("- **References**: Mitsuba 3 path traces stored in `tests/reference/` (see its README):")
    for cap in caps:
        i = cap["info"]
        nf = i.get("noise_floor_relmse", {})
        L.append(f"  - `{cap['stem']}`: {i.get('spp')} spp, seed {i.get('seed')}, {i.get('size')}, Mitsuba "
                 f"{i.get('mitsuba')} `{i.get('variant')}`; noise floor (relMSE of the reference itself) "
                 f"direct {nf.get('direct', float('nan')):.1e}, full {nf.get('full', float('nan')):.1e}"
                 + (f", indirect {nf.get('indirect', float('nan')):.1e}" if has_indirect else "") + ".")
    L.append("- **Comparisons**: `direct` = our `direct` + `emission` layers (emission seen directly + the spot "
             "lights) against the reference `direct` (emission + direct light from every emitter); `full` = our "
             "`combined` (emission + direct + the indirect light from VPLs when `vpl_gather.enabled`, with the "
             "frame's VPL settings) against the reference `full` (all bounces), so `full` errors include the "
             "indirect light the frame misses (too few bounces, clamping) or gets wrong."
             + (" `indirect` (frames with the `indirect` layer) = our `indirect` layer (bounded gather, "
                "`min(G, b)`) against the reference `indirect` (`full − direct`, light reflected at least once): "
                "the many-light part alone." if has_indirect else ""))
    L.append(f"- **Metrics** (`scripts/metrics.py`): RMSE in radiance units; relMSE = mean((ours − ref)² / "
             f"(ref² + {metrics.RELMSE_EPSILON})); mean FLIP, LDR (both clamped to [0, 1] and sRGB-encoded) and "
             "HDR (flip-evaluator's HDR-FLIP over its automatic exposure range); energy ratio = sum(ours) / "
             "sum(ref). Values below a scene's noise floor are noise of the reference, not error.")
    L.append(f"- **Corners** (`corner …` columns): the metrics over a mask of concave corners and edges, where "
             "surfaces meet: a pixel is in it when its 5×5 neighbourhood holds a surface point (from our `depth` "
             f"and `normal` layers) whose normal differs by more than {CORNER_ANGLE_DEG:.0f}°, which faces it and "
             f"lies within {CORNER_MAX_DISTANCE} × depth (occlusion boundaries are left out). This is where "
             "clamped VPL contributions will lose energy; the masks are shown below the image strips.")
    emissive = [c for c, _, e, _ in frames_seen if e]
    if emissive:
        L.append("- **Emissive surfaces** do not light other surfaces in our renderer yet, but they do in the "
                 "references (area lights), so `direct` errors of " + ", ".join(f"`{c}`" for c in emissive)
                 + " include that missing light.")
    L.append("")
    L.append("## Results\n")
    L.append("One row per frame × comparison (`results.csv` holds the same with every pass and more digits). "
             "Configuration = capture scene / frame name with its sweep values.\n")
    L.append(markdown_table(header, body))
    L.append("")
    L.append("### GPU time per pass (median ms)\n")
    passes = []
    for r in rows:
        for p in r["gpu_ms"]:
            if p not in passes:
                passes.append(p)
    ph = ["configuration", "frame"] + passes
    pb = [[r["configuration"], fmt(r["gpu_total_ms"], "ms")] + [fmt(r["gpu_ms"].get(p, float("nan")), "ms")
                                                                for p in passes]
          for r in rows if r["comparison"] == COMPARISONS[0][0]]
    L.append(markdown_table(ph, pb))
    L.append("")
    if plots:
        L.append("## Time against error\n")
        L.append("For each swept setting: median GPU frame time (x, log) against relMSE (y, log) and mean LDR-FLIP (y), "
                 f"one row per comparison ({rows_text}, top to bottom). One colour per technique, one line per value "
                 "of the other swept settings; each point is labelled with the swept value. Down-left is better.\n")
        for key, name in plots:
            L.append(f"### `{key}`\n\n![time against error, {key}]({name})\n")
    L.append("## Image strips\n")
    L.append("Per frame: top row `direct` — ours | reference | LDR-FLIP error map (magma: black 0, white 1); "
             "second row `full` — the same for `combined` against `full`"
             + ("; third row (frames with the `indirect` layer) `indirect` against the reference `indirect`"
                if has_indirect else "")
             + ". Images are linear radiance clamped to [0, 1] and sRGB-encoded (no tone mapping), at the "
             "reference size.\n")
    for config, sname, _e, npx in frames_seen:
        L.append(f"- `{config}`: ![{config}](strips/{sname})")
    L.append("")
    L.append("### Corner masks\n")
    L.append("The pixels of the `corner …` columns (blue, over our `combined` image), one per scene:\n")
    for stem, (mname, npx) in masks.items():
        L.append(f"- `{stem}` ({npx} pixels): ![corners of {stem}](strips/{mname})")
    L.append("")
    path.write_text("\n".join(L))


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description="speed against error: capture, compare with the references, report")
    ap.add_argument("captures", nargs="+", metavar="CAPTURE.json")
    ap.add_argument("-o", "--output", required=True, metavar="DIR")
    ap.add_argument("--references", default=str(ROOT / "tests" / "reference"))
    ap.add_argument("--exe", default=str(DEFAULT_EXE))
    ap.add_argument("--keep-exr", action="store_true", help="keep the capture's EXRs in DIR/capture")
    args = ap.parse_args(argv)
    return run_guarded(run, args, argv, "report.md")


if __name__ == "__main__":
    sys.exit(main())
