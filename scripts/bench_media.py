#!/usr/bin/env python3
"""Participating media on scenes/cornell_smoke.json, measured in one run:

    scripts/bench_media.py -o DIR [--exe build/app/manylights] [--frames N] [--parts 1,2,3,4] [--quick] [--keep-exr]
                           [--references tests/reference]

  1. media.integrator = epipolar against brute at 512² and 1024²: the media_single pass's GPU time, brute / epipolar
     (the issue's goal: at least 5x at 512², more at 1024²), and the error between them (the goal: mean FLIP at most
     0.02) as mean FLIP (HDR, and LDR of the clamped sRGB image), relMSE, the 4x4-block relMSE of scripts/metrics.py
     and the energy ratio, on the media_single layer and on the combined picture. The epipolar settings are the
     registered defaults (`manylights settings --json`, printed in the report), and at 512² a few alternatives too (the
     issue's first guess, no refinement by value, more of it, denser sampling), so that the defaults can be read against them.
  2. AVSM with 4, 8 and 16 nodes against media.transmittance = raymarch (brute integrator, 512²): the error of the
     direct and media_single layers, the memory of avsm.nodes (avsm.resolution² x lights x nodes / 2 RGBA32F layers:
     the pass's own size rule) and the GPU time of avsm, media_single and direct.
  3. The frame with media at 512², as the scene defines it (1024 VPLs, 4 bounces), by pass (median GPU ms), with the
     brute and the epipolar integrator.
  4. Multiple scattering in the medium (media VPLs) and its bias compensation:
     a. the frame by pass for vpl_sample.count 256, 1024 and 4096 at 128², and 256 and 1024 at 256² (4096 VPLs at 256²
        take about a minute a frame on llvmpipe: left out), media settings the registered defaults;
     b. the compensation's cost at 128², b = vpl_gather.bound = 4, 1024 VPLs: media_compensation.iterations 2 (and 1)
        against 0, the ratios of the frame's GPU time, of the media passes (every pass named media_*: media_grid,
        media_single, media_vpl, media_compensation; also per frame: 1 + media_compensation / that frame's other
        media passes, which the load on the machine cancels in) and of the multiple-scattering passes (media_vpl +
        media_compensation over media_vpl); the goal: two steps cost at most +50 % of the media passes (both
        ratios);
     c. media_compensation.transmittance march against average (the same frame, 2 iterations): the media_compensation
        pass's time, the media_compensation layer of average against march's (relMSE, 4x4-block relMSE, energy), and
        the combined picture of each (and of iterations 0) against the Mitsuba reference `full`
        (tests/reference/cornell_smoke.full.exr, 128²: whole image and the medium's pixels, mltools.media).
     The frames of b and c are one capture, interleaved (0, 2 march, 2 average, 1, 0, 2 march, 2 average): each time is
     the mean of its two renders, and the images of the two must be the same.

Timing: every configuration renders `warmup` frames and `frames` timed ones (GPU timer medians); in part 1 brute and
epipolar are rendered twice each, interleaved (brute, epipolar, alternatives, brute, epipolar), and the time ratio is
mean(brute) / mean(epipolar): the machine's load drifts over a run, and the spread of the two is shown. The timed
frames of parts 1 and 2 leave the VPL passes out (vpl_gather.enabled = false: their time says nothing about media and
dominates the frame on llvmpipe); media_single and T_cam do not depend on them. The combined picture of part 1 is
rendered once more per configuration with VPLs on (part 1's `picture` captures, vpl_sample.count = 256): with the walls
unlit the HDR-FLIP of the media's halo against black counts several times more than in the real frame.

On llvmpipe (Mesa's CPU rasteriser) absolute times move with the machine's load and say nothing about a GPU: read the
ratios, each measured within one capture.

DIR gets bench_media.md (the tables, also printed to stdout), epipolar.csv, avsm.csv, frame_passes.csv,
multiple_frame.csv, compensation.csv (the parts run: --parts) and captures/
(each capture script with its capture.json and timings.csv; the EXRs only with --keep-exr). Everything is written to a
temporary folder next to DIR and renamed at the end, so a failure leaves DIR as it was. --quick renders 48² and 64²
with few VPLs and one timed frame (part 4 b and c stay at the reference's 128², with 64 VPLs): it checks that the
benchmark runs end to end, its numbers mean little.

Exit status: 0 success, 1 runtime failure (the renderer or a library failed), 2 bad input (named in one line).
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from mltools.bootstrap import require
require(__name__, "numpy", "OpenEXR", "flip_evaluator")

import numpy as np  # noqa: E402

import metrics  # noqa: E402  (scripts/metrics.py)
from mltools import DEFAULT_EXE, ROOT  # noqa: E402
from mltools.errors import BadInput, Failure, run_guarded  # noqa: E402
from mltools.folders import replace_folder  # noqa: E402
from mltools.inputs import int_option  # noqa: E402
from mltools.media import errors as reference_errors, medium_mask  # noqa: E402
from mltools.passes import ordered_pass_names, pass_order_or_fallback  # noqa: E402
from mltools.runner import capture_layer as layer, check_exe, run_capture, run_exe, script_command  # noqa: E402
from mltools.tables import fmt, section, write_csv  # noqa: E402

SCENE = ROOT / "scenes" / "cornell_smoke.json"
GOAL_SPEEDUP, GOAL_FLIP, GOAL_SIZE = 5.0, 0.02, 512
GOAL_COMPENSATION_COST = 1.5    # part 4b: the media passes with two compensation steps at most 1.5 x those without
PARTS = (1, 2, 3, 4)
EPIPOLAR_KEYS = ("epipolar.slices", "epipolar.samples", "epipolar.initial_step", "epipolar.threshold",
                 "epipolar.depth_threshold")

# The alternatives rendered at the first size besides the defaults (settings over the defaults).
ALTERNATIVES = [
    ("issue's first guess", {"epipolar.slices": 512, "epipolar.samples": 512, "epipolar.initial_step": 16,
                             "epipolar.threshold": 0.02}),
    ("no value refinement", {"epipolar.threshold": 1.0}),     # faster, but smears a light inside the medium
    ("refinement 0.8", {"epipolar.threshold": 0.8}),
    ("denser", {"epipolar.slices": 256, "epipolar.samples": 512, "epipolar.initial_step": 4,
                "epipolar.threshold": 0.3}),
]

FULL = {
    "sizes": [512, 1024],
    "warmup": 1,
    "frames": 3,
    "alternatives": ALTERNATIVES,
    "picture_vpls": 256,          # VPLs of the pictures whose combined layer is compared
    "avsm_size": 512,
    "avsm_nodes": [4, 8, 16],
    "frame_size": 512,
    "frame_settings": {},         # the scene's own (1024 VPLs, 4 bounces)
    "multiple_sizes": {128: [256, 1024, 4096], 256: [256, 1024]},    # part 4a: size -> vpl_sample.count
    "compensation_size": 128,     # part 4b, c: the reference's size
    "compensation_vpls": 1024,
    "compensation_bound": 4,
}
QUICK = {
    "sizes": [48, 64],
    "warmup": 1,
    "frames": 1,
    "alternatives": ALTERNATIVES[1:2],
    "picture_vpls": 16,
    "avsm_size": 48,
    "avsm_nodes": [4, 16],
    "frame_size": 48,
    "frame_settings": {"vpl_sample.count": 64, "vpl_sample.bounces": 2},
    "multiple_sizes": {48: [32, 64]},
    "compensation_size": 128,
    "compensation_vpls": 64,
    "compensation_bound": 4,
}


# ------------------------------------------------------------------------------------------------------ helpers

def registered_defaults(exe) -> dict:
    """The registered default of every setting, from `manylights settings --json`."""
    p = run_exe(exe, ["settings", "--json"], "manylights settings --json", echo=False, timeout=60)
    try:
        return {s["key"]: s["default"] for s in json.loads(p.stdout)}
    except (ValueError, KeyError, TypeError) as e:
        raise Failure(f"manylights settings --json: unexpected output: {e}") from None


def script(settings, size, frames, layers, warmup, timed):
    return {"version": 1, "scene": str(SCENE),
            "settings": dict({"render.size": [size, size], "output.exr_pixel_type": "float",
                               "ssbc.iterations": 0}, **settings),
            "outputs": ["exr"], "layers": layers, "timing": {"warmup": warmup, "frames": timed}, "frames": frames}


def errors(test, reference, prefix):
    """The error metrics of one layer (HxWx3 float arrays), keys prefixed."""
    return {f"{prefix}_flip": metrics.flip_mean(test, reference),
            f"{prefix}_flip_ldr": metrics.flip_mean(test, reference, hdr=False),
            f"{prefix}_relmse": metrics.relmse(test, reference),
            f"{prefix}_block_relmse": metrics.block_relmse(test, reference),
            f"{prefix}_energy": metrics.energy_ratio(test, reference)}


def ms(frame, name):
    return frame["gpu_ms"].get(name, 0.0)


def keep_exrs(args, folder, keep, name):
    if args.keep_exr:
        for f in folder.glob("*.exr"):
            shutil.copy(f, keep / name / f.name)
    shutil.rmtree(folder, ignore_errors=True)


# ------------------------------------------------------------------------------------ 1. epipolar against brute

def epipolar_configs(cfg, size, defaults):
    """(label, settings) of the epipolar frames at this size: the defaults, then the alternatives at the first size."""
    base = {k: defaults[k] for k in EPIPOLAR_KEYS}
    configs = [("defaults", dict(base))]
    if size == cfg["sizes"][0]:
        configs += [(label, dict(base, **over)) for label, over in cfg["alternatives"]]
    return configs


def frame_name(label):
    return "epipolar_" + "".join(c if c.isalnum() else "_" for c in label).strip("_")


def measure_epipolar(args, cfg, exe, size, defaults, work, keep):
    configs = epipolar_configs(cfg, size, defaults)
    epi = lambda label, settings, n: {"name": f"{frame_name(label)}_{n}",  # noqa: E731
                                      "settings": dict(settings, **{"media.integrator": "epipolar"})}
    frames = [{"name": "brute_1"}, epi(*configs[0], 1)]
    frames += [epi(label, s, 1) for label, s in configs[1:]]
    frames += [{"name": "brute_2"}, epi(*configs[0], 2)]
    timing = script({"vpl_gather.enabled": False, "media.integrator": "brute"}, size, frames,
                    ["media_single", "transmittance"], cfg["warmup"], cfg["frames"])
    name = f"epipolar_{size}"
    summary, folder = run_capture(exe, timing, name, work, keep)
    fr = {f["frame"]: f for f in summary["frames"]}
    ref_media = layer(folder, fr["brute_1"], "media_single")
    if not np.array_equal(ref_media, layer(folder, fr["brute_2"], "media_single")):
        print(f"warning: {name}: the two brute-force frames differ (media_single)", file=sys.stderr)
    brute_ms = [ms(fr["brute_1"], "media_single"), ms(fr["brute_2"], "media_single")]
    rows, images = [], {}
    for i, (label, settings) in enumerate(configs):
        runs = [fr[f"{frame_name(label)}_{n}"] for n in ((1, 2) if i == 0 else (1,))]
        epi_ms = [ms(r, "media_single") for r in runs]
        row = {"size": size, "config": label, "settings": settings, "brute_ms": float(np.mean(brute_ms)),
               "brute_ms_all": brute_ms, "epipolar_ms": float(np.mean(epi_ms)), "epipolar_ms_all": epi_ms}
        row["speedup"] = row["brute_ms"] / row["epipolar_ms"] if row["epipolar_ms"] > 0 else float("nan")
        # The same ratio with each media_single time over its own frame's avsm time (the same work in every frame
        # here): the machine's load, which moves whole frames, cancels.
        brute_rel = np.mean([ms(fr[n], "media_single") / ms(fr[n], "avsm") for n in ("brute_1", "brute_2")])
        epi_rel = np.mean([ms(r, "media_single") / ms(r, "avsm") for r in runs])
        row["speedup_normalised"] = float(brute_rel / epi_rel) if epi_rel > 0 else float("nan")
        row.update(errors(layer(folder, runs[0], "media_single"), ref_media, "media"))
        row.update(errors(layer(folder, runs[0], "transmittance"), layer(folder, fr["brute_1"], "transmittance"),
                          "tcam"))
        rows.append(row)
    keep_exrs(args, folder, keep, name)

    # The combined picture with VPLs on (rendered once each, not timed).
    frames = [{"name": "brute"}] + [{"name": frame_name(label), "settings": dict(s, **{"media.integrator": "epipolar"})}
                                    for label, s in configs]
    picture = script({"vpl_sample.count": cfg["picture_vpls"], "media.integrator": "brute"}, size, frames,
                     ["combined", "indirect"], 0, 1)
    name = f"picture_{size}"
    summary, folder = run_capture(exe, picture, name, work, keep)
    fr = {f["frame"]: f for f in summary["frames"]}
    ref = layer(folder, fr["brute"], "combined")
    ref_indirect = layer(folder, fr["brute"], "indirect")
    for row, (label, _) in zip(rows, configs):
        f = fr[frame_name(label)]
        if not np.array_equal(layer(folder, f, "indirect"), ref_indirect):
            print(f"warning: {name}: the indirect light differs between brute and {label} (not the same VPLs?)",
                  file=sys.stderr)
        row.update(errors(layer(folder, f, "combined"), ref, "combined"))
    keep_exrs(args, folder, keep, name)
    return rows, summary.get("gl", {})


# ------------------------------------------------------------------------------- 2. AVSM against ray marching

def measure_avsm(args, cfg, exe, defaults, work, keep):
    size = cfg["avsm_size"]
    frames = [{"name": "raymarch", "settings": {"media.transmittance": "raymarch"}}]
    frames += [{"name": f"avsm_{n}", "settings": {"media.transmittance": "avsm", "avsm.nodes": n}}
               for n in cfg["avsm_nodes"]]
    s = script({"vpl_gather.enabled": False, "media.integrator": "brute"}, size, frames,
               ["direct", "media_single", "combined"], cfg["warmup"], cfg["frames"])
    name = f"avsm_{size}"
    summary, folder = run_capture(exe, s, name, work, keep)
    fr = {f["frame"]: f for f in summary["frames"]}
    lights = len(json.loads(SCENE.read_text()).get("lights", []))
    resolution = int(defaults["avsm.resolution"])
    ref = {k: layer(folder, fr["raymarch"], k) for k in ("direct", "media_single")}
    rows = []
    for f in frames:
        r = fr[f["name"]]
        nodes = f["settings"].get("avsm.nodes")
        row = {"transmittance": f["settings"]["media.transmittance"], "nodes": nodes,
               "bytes": resolution * resolution * max(lights, 1) * (nodes // 2) * 16 if nodes else 0,
               "avsm_ms": ms(r, "avsm"), "media_single_ms": ms(r, "media_single"), "direct_ms": ms(r, "direct")}
        row["sum_ms"] = row["avsm_ms"] + row["media_single_ms"] + row["direct_ms"]
        for k in ("direct", "media_single"):
            row.update(errors(layer(folder, r, k), ref[k], k))
        rows.append(row)
    keep_exrs(args, folder, keep, name)
    return rows, resolution, lights


# ------------------------------------------------------------------------------------------ 3. frame by pass

def measure_frame(args, cfg, exe, work, keep):
    size = cfg["frame_size"]
    frames = [{"name": "brute", "settings": {"media.integrator": "brute"}},
              {"name": "epipolar", "settings": {"media.integrator": "epipolar"}}]
    s = script(dict(cfg["frame_settings"]), size, frames, ["combined"], cfg["warmup"], cfg["frames"])
    name = f"frame_{size}"
    summary, folder = run_capture(exe, s, name, work, keep)
    rows = [{"integrator": f["frame"], "passes": f["gpu_ms"], "total_ms": f["gpu_total_ms"]}
            for f in summary["frames"]]
    keep_exrs(args, folder, keep, name)
    return rows, s["settings"]


# ------------------------------------------------------------- 4. multiple scattering and its bias compensation

def media_ms(frame):
    """GPU ms of the media passes of a frame (every pass named media_*)."""
    return sum(v for k, v in frame["gpu_ms"].items() if k.startswith("media_"))


def measure_vpl_counts(args, cfg, exe, work, keep):
    """4a: the frame by pass for each size and vpl_sample.count (media settings the registered defaults)."""
    rows = []
    for size, counts in cfg["multiple_sizes"].items():
        frames = [{"name": f"vpls_{n}", "settings": {"vpl_sample.count": n}} for n in counts]
        s = script({}, size, frames, ["combined"], cfg["warmup"], cfg["frames"])
        name = f"multiple_frame_{size}"
        t0 = time.monotonic()
        summary, folder = run_capture(exe, s, name, work, keep)
        wall = time.monotonic() - t0
        for n, f in zip(counts, summary["frames"]):
            rows.append({"size": size, "count": n, "passes": f["gpu_ms"], "total_ms": f["gpu_total_ms"],
                         "capture_wall_s": wall})
        keep_exrs(args, folder, keep, name)
        gl = summary.get("gl", {})
    return rows, gl


COMPENSATION_FRAMES = [   # (configuration, repeat, settings): interleaved
    ("iterations 0", 1, {"media_compensation.iterations": 0}),
    ("iterations 2, march", 1, {"media_compensation.iterations": 2, "media_compensation.transmittance": "march"}),
    ("iterations 2, average", 1, {"media_compensation.iterations": 2, "media_compensation.transmittance": "average"}),
    ("iterations 1, march", 1, {"media_compensation.iterations": 1, "media_compensation.transmittance": "march"}),
    ("iterations 0", 2, {"media_compensation.iterations": 0}),
    ("iterations 2, march", 2, {"media_compensation.iterations": 2, "media_compensation.transmittance": "march"}),
    ("iterations 2, average", 2, {"media_compensation.iterations": 2, "media_compensation.transmittance": "average"}),
]


def measure_compensation(args, cfg, exe, work, keep):
    """4b and 4c in one capture: the compensation's time by iterations and transmittance, the media_compensation
    layer of average against march's, and every configuration's combined picture against the reference `full`."""
    ref_file = Path(args.references) / "cornell_smoke.full.exr"
    if not ref_file.is_file():
        raise BadInput(f"{ref_file}: reference not found (--references)")
    ref = metrics.read_exr_layer(ref_file, "full")[..., :3].astype(np.float64)
    size = cfg["compensation_size"]
    if ref.shape[:2] != (size, size):
        raise BadInput(f"{ref_file}: {ref.shape[1]}x{ref.shape[0]}, expected {size}x{size}")
    fname = lambda label, rep: "".join(c if c.isalnum() else "_" for c in label) + f"_{rep}"  # noqa: E731
    frames = [{"name": fname(label, rep), "settings": settings} for label, rep, settings in COMPENSATION_FRAMES]
    s = script({"vpl_sample.count": cfg["compensation_vpls"], "vpl_gather.bound": cfg["compensation_bound"]}, size,
               frames, ["combined", "transmittance", "media_multiple", "media_residual", "media_compensation"],
               cfg["warmup"], cfg["frames"])
    name = f"compensation_{size}"
    summary, folder = run_capture(exe, s, name, work, keep)
    fr = {f["frame"]: f for f in summary["frames"]}
    labels = list(dict.fromkeys(label for label, _, _ in COMPENSATION_FRAMES))
    rows = {}
    for label in labels:
        runs = [fr[fname(label, rep)] for lb, rep, _ in COMPENSATION_FRAMES if lb == label]
        L = {k: layer(folder, runs[0], k)[..., :3] for k in ("combined", "transmittance", "media_compensation",
                                                             "media_residual")}
        for r in runs[1:]:
            if not np.array_equal(layer(folder, r, "combined")[..., :3], L["combined"]):
                print(f"warning: {name}: the renders of '{label}' differ (combined)", file=sys.stderr)
        row = {"config": label, "renders": len(runs),
               "total_ms": float(np.mean([r["gpu_total_ms"] for r in runs])),
               "total_ms_all": [r["gpu_total_ms"] for r in runs],
               "media_ms": float(np.mean([media_ms(r) for r in runs])),
               "media_vpl_ms": float(np.mean([ms(r, "media_vpl") for r in runs])),
               "media_compensation_ms": float(np.mean([ms(r, "media_compensation") for r in runs])),
               "media_compensation_ms_all": [ms(r, "media_compensation") for r in runs],
               # the compensation over the same frame's other media_* passes (the same work in every frame: the
               # machine's load, which slows whole frames, cancels)
               "media_ratio_per_frame": float(np.mean([1 + ms(r, "media_compensation")
                                                       / (media_ms(r) - ms(r, "media_compensation"))
                                                       for r in runs])),
               "sum_compensation": float(L["media_compensation"].sum()),
               "sum_residual": float(L["media_residual"].sum())}
        m, _ = reference_errors(L["combined"], ref, medium_mask(L["transmittance"]))
        row.update({f"combined_{k}": v for k, v in m.items()})
        row["images"] = L
        rows[label] = row
    base = rows["iterations 0"]
    for row in rows.values():
        row["total_ratio"] = row["total_ms"] / base["total_ms"]
        row["media_ratio"] = row["media_ms"] / base["media_ms"]
        row["multiple_ratio"] = (row["media_vpl_ms"] + row["media_compensation_ms"]) / base["media_vpl_ms"] \
            if base["media_vpl_ms"] > 0 else float("nan")
    march = rows["iterations 2, march"]["images"]["media_compensation"]
    for row in rows.values():
        c = row.pop("images")["media_compensation"]
        if row["config"].startswith("iterations 2"):
            row["comp_relmse"] = metrics.relmse(c, march)
            row["comp_block_relmse"] = metrics.block_relmse(c, march)
            row["comp_energy"] = metrics.energy_ratio(c, march)
    keep_exrs(args, folder, keep, name)
    return list(rows.values()), summary.get("gl", {})


# ------------------------------------------------------------------------------------------------------- output

def verdict(row):
    if row["size"] != GOAL_SIZE:
        return "–"
    fast = min(row["speedup"], row["speedup_normalised"]) >= GOAL_SPEEDUP
    return ", ".join([f"speed {'yes' if fast else 'no'}",
                      f"combined FLIP {'yes' if row['combined_flip'] <= GOAL_FLIP else 'no'}",
                      f"media_single FLIP {'yes' if row['media_flip'] <= GOAL_FLIP else 'no'}"])


def tables(cfg, epi, avsm, resolution, lights, frame, frame_settings, order, defaults):
    """The markdown sections of parts 1 to 3 (those run: a part not run has no rows)."""
    md = []

    def table(title, header, body, note=None):
        md.extend(section(title, header, body, note))

    if epi:
        d = ", ".join(f"`{k}` = {defaults[k]:g}" for k in EPIPOLAR_KEYS)
        table("1. Epipolar sampling against brute force (cornell_smoke)",
              ["size", "epipolar", "brute ms", "epipolar ms", "brute / epipolar", "per avsm ms", "media FLIP", "LDR", "relMSE",
               "4x4 relMSE", "energy", "combined FLIP", "LDR", "relMSE", "energy", "T_cam FLIP",
               f"goal at {GOAL_SIZE}² (≥ {GOAL_SPEEDUP:g}x, FLIP ≤ {GOAL_FLIP:g})"],
              [[f"{r['size']}²", r["config"],
                fmt(r["brute_ms"], 0) + " (" + " / ".join(fmt(x, 0) for x in r["brute_ms_all"]) + ")",
                fmt(r["epipolar_ms"], 1) + (" (" + " / ".join(fmt(x, 1) for x in r["epipolar_ms_all"]) + ")"
                                            if len(r["epipolar_ms_all"]) > 1 else ""),
                fmt(r["speedup"], 2), fmt(r["speedup_normalised"], 2), fmt(r["media_flip"], 4), fmt(r["media_flip_ldr"], 4), fmt(r["media_relmse"], kind="e"),
                fmt(r["media_block_relmse"], kind="e"), fmt(r["media_energy"], 4), fmt(r["combined_flip"], 4),
                fmt(r["combined_flip_ldr"], 4), fmt(r["combined_relmse"], kind="e"), fmt(r["combined_energy"], 4),
                fmt(r["tcam_flip"], 4), verdict(r)] for r in epi],
              f"Registered defaults: {d}. Times: GPU ms of the media_single pass (medians of {cfg['frames']} timed "
              "frames after a warm-up, VPL passes off); brute force and the defaults rendered twice each, interleaved "
              "(both shown; the ratio is of their means). `per avsm ms`: the same ratio of media_single times each "
              "divided by its own frame's avsm time (identical work in every frame: the load on the machine, which "
              "slows whole frames, cancels); the goal's speed counts as met when both are. Errors of epipolar against brute force: `media` the "
              "media_single layer alone (mostly black: HDR-FLIP's exposures reach far into its dark fringe), `combined` "
              f"the composited picture with {cfg['picture_vpls']} VPLs, `T_cam` the transmittance layer. Alternatives: "
              + "; ".join(f"{label}: " + ", ".join(f"{k.split('.')[1]} {v:g}" for k, v in over.items())
                          for label, over in cfg["alternatives"]) + ".")
    if avsm:
        table(f"2. AVSM against ray-marched light transmittance ({cfg['avsm_size']}², brute integrator)",
              ["transmittance", "nodes", "avsm.nodes bytes", "avsm ms", "media_single ms", "direct ms",
               "avsm + media_single + direct ms", "direct FLIP", "direct relMSE", "direct energy", "media FLIP",
               "media relMSE", "media 4x4 relMSE", "media energy"],
              [[r["transmittance"], r["nodes"] or "–", f"{r['bytes']:,}" if r["bytes"] else "–", fmt(r["avsm_ms"], 1),
                fmt(r["media_single_ms"], 1), fmt(r["direct_ms"], 1), fmt(r["sum_ms"], 1),
                fmt(r["direct_flip"], 4), fmt(r["direct_relmse"], kind="e"), fmt(r["direct_energy"], 4),
                fmt(r["media_single_flip"], 4), fmt(r["media_single_relmse"], kind="e"),
                fmt(r["media_single_block_relmse"], kind="e"), fmt(r["media_single_energy"], 4)] for r in avsm],
              f"Errors against media.transmittance = raymarch (the reference; its own row is 0). Memory: avsm.resolution² "
              f"({resolution}²) x {lights} spot light(s) x nodes / 2 RGBA32F layers (16 bytes a texel).")
    if frame:
        passes = ordered_pass_names(frame, order)
        table(f"3. The frame with media at {cfg['frame_size']}² by pass (median GPU ms)",
              ["pass"] + [r["integrator"] for r in frame],
              [[p] + [fmt(r["passes"].get(p, float("nan")), 1) for r in frame] for p in passes]
              + [["**total**"] + [fmt(r["total_ms"], 1) for r in frame]],
              "Settings: " + (", ".join(f"`{k}` = {v}" for k, v in frame_settings.items() if k != "output.exr_pixel_type")
                              or "the scene's") + f"; {cfg['frames']} timed frames after {cfg['warmup']} warm-up.")
    return md


def write_csvs(tmp, epi, avsm, frame, order):
    """The CSV files of parts 1 to 3 (those run)."""
    if epi:
        metric_keys = [f"{p}_{m}" for p in ("media", "combined", "tcam")
                       for m in ("flip", "flip_ldr", "relmse", "block_relmse", "energy")]
        write_csv(tmp / "epipolar.csv",
                  ["size", "config"] + list(EPIPOLAR_KEYS) + ["brute_ms", "epipolar_ms", "speedup", "speedup_per_avsm"]
                  + metric_keys,
                  [[r["size"], r["config"]] + [r["settings"][k] for k in EPIPOLAR_KEYS]
                   + [r["brute_ms"], r["epipolar_ms"], r["speedup"], r["speedup_normalised"]]
                   + [r[k] for k in metric_keys] for r in epi])
    if avsm:
        avsm_keys = [f"{p}_{m}" for p in ("direct", "media_single") for m in ("flip", "flip_ldr", "relmse",
                                                                              "block_relmse", "energy")]
        write_csv(tmp / "avsm.csv",
                  ["transmittance", "nodes", "avsm_nodes_bytes", "avsm_ms", "media_single_ms", "direct_ms", "sum_ms"]
                  + avsm_keys,
                  [[r["transmittance"], r["nodes"], r["bytes"], r["avsm_ms"], r["media_single_ms"], r["direct_ms"],
                    r["sum_ms"]] + [r[k] for k in avsm_keys] for r in avsm])
    if frame:
        passes = ordered_pass_names(frame, order)
        write_csv(tmp / "frame_passes.csv", ["integrator", "gpu_total_ms"] + [f"gpu_ms.{p}" for p in passes],
                  [[r["integrator"], r["total_ms"]] + [r["passes"].get(p) for p in passes] for r in frame])


COMBINED_KEYS = ("energy", "relmse", "block_relmse", "flip_hdr", "medium_energy", "medium_relmse",
                 "medium_block_relmse", "medium_flip_hdr")


def write_csvs_multiple(tmp, vpl_rows, comp_rows, order):
    """The CSV files of part 4."""
    if vpl_rows:
        passes = ordered_pass_names(vpl_rows, order)
        write_csv(tmp / "multiple_frame.csv", ["size", "vpl_sample_count", "gpu_total_ms"]
                  + [f"gpu_ms.{p}" for p in passes],
                  [[r["size"], r["count"], r["total_ms"]] + [r["passes"].get(p) for p in passes] for r in vpl_rows])
    if comp_rows:
        keys = ["total_ms", "media_ms", "media_vpl_ms", "media_compensation_ms", "total_ratio", "media_ratio",
                "media_ratio_per_frame", "multiple_ratio", "sum_compensation", "sum_residual", "comp_relmse", "comp_block_relmse",
                "comp_energy"] + [f"combined_{k}" for k in COMBINED_KEYS]
        write_csv(tmp / "compensation.csv", ["config", "renders"] + keys,
                  [[r["config"], r["renders"]] + [r.get(k) for k in keys] for r in comp_rows])


def tables_multiple(cfg, vpl_rows, comp_rows, order):
    """The markdown sections of part 4 (those run)."""
    md = []
    timing = f"medians of {cfg['frames']} timed frames after {cfg['warmup']} warm-up"
    if vpl_rows:
        passes = ordered_pass_names(vpl_rows, order)
        cols = [f"{r['size']}², {r['count']} VPLs" for r in vpl_rows]
        md.extend(section("4a. The frame with multiple scattering in the medium by pass (median GPU ms)",
                          ["pass"] + cols,
                          [[p] + [fmt(r["passes"].get(p, float("nan")), 1) for r in vpl_rows] for p in passes]
                          + [["**total**"] + [fmt(r["total_ms"], 1) for r in vpl_rows]]
                          + [["media_* passes"] + [fmt(media_ms({"gpu_ms": r["passes"]}), 1) for r in vpl_rows]],
                          f"vpl_sample.count as the column says (vpl_sample.media_count −1: half as many random walks "
                          f"through the medium on top), every other setting the registered default; {timing}. Sizes: "
                          + ", ".join(f"{size}² ({', '.join(str(n) for n in counts)} VPLs; capture "
                                      f"{next(r['capture_wall_s'] for r in vpl_rows if r['size'] == size):.0f} s wall)"
                                      for size, counts in cfg["multiple_sizes"].items()) + "."))
    if comp_rows:
        base = next(r for r in comp_rows if r["config"] == "iterations 0")
        two = next(r for r in comp_rows if r["config"] == "iterations 2, march")
        goal = "PASS" if max(two["media_ratio"], two["media_ratio_per_frame"]) <= GOAL_COMPENSATION_COST else "MISS"
        size, n, b = cfg["compensation_size"], cfg["compensation_vpls"], cfg["compensation_bound"]
        md.extend(section(f"4b. The compensation's cost ({size}², b = {b:g}, {n} VPLs; mean GPU ms of the renders)",
                          ["configuration", "renders", "frame ms", "media_* ms", "media_vpl ms",
                           "media_compensation ms", "frame / iterations 0", "media_* / iterations 0",
                           "media_* per frame", "(media_vpl + compensation) / media_vpl",
                           f"goal: media_* ≤ {GOAL_COMPENSATION_COST:g}x with 2 steps"],
                          [[r["config"], r["renders"], fmt(r["total_ms"], 1), fmt(r["media_ms"], 1),
                            fmt(r["media_vpl_ms"], 1), fmt(r["media_compensation_ms"], 1) + (
                                " (" + " / ".join(fmt(x, 1) for x in r["media_compensation_ms_all"]) + ")"
                                if r["renders"] > 1 else ""),
                            fmt(r["total_ratio"], 3), fmt(r["media_ratio"], 3), fmt(r["media_ratio_per_frame"], 3),
                            fmt(r["multiple_ratio"], 3),
                            goal if r is two else ""] for r in comp_rows],
                          f"One capture, interleaved ({', '.join(f[0] for f in COMPENSATION_FRAMES)}); {timing}. "
                          "media_* = every pass named media_* (media_grid, media_single, media_vpl, "
                          "media_compensation); `media_* per frame` = 1 + media_compensation / the same frame's other "
                          "media_* passes (their work is the same in every frame, so the machine's load, which slows "
                          "whole frames, cancels); the goal counts as met when both media_* ratios are. Without "
                          f"compensation the frame is {fmt(base['total_ms'], 0)} ms, its media_* passes "
                          f"{fmt(base['media_ms'], 0)} ms; two steps add {fmt(two['media_compensation_ms'], 0)} ms: "
                          f"{goal} (media_* × {two['media_ratio']:.2f}, per frame × "
                          f"{two['media_ratio_per_frame']:.2f}; the frame × {two['total_ratio']:.3f}; the "
                          f"multiple-scattering passes × {two['multiple_ratio']:.2f})."))
        md.extend(section(f"4c. media_compensation.transmittance: march against average ({size}², b = {b:g}, {n} "
                          "VPLs)",
                          ["configuration", "media_compensation ms", "compensation sum", "/ media_residual sum",
                           "vs march: relMSE", "4x4 relMSE", "energy", "combined vs ref: energy", "relMSE",
                           "4x4 relMSE", "HDR-FLIP", "plume energy", "plume relMSE", "plume 4x4 relMSE",
                           "plume HDR-FLIP"],
                          [[r["config"], fmt(r["media_compensation_ms"], 1), fmt(r["sum_compensation"], 3),
                            fmt(r["sum_compensation"] / r["sum_residual"], 3) if r["sum_residual"] > 0 else "–",
                            fmt(r.get("comp_relmse"), kind="e"), fmt(r.get("comp_block_relmse"), kind="e"),
                            fmt(r.get("comp_energy"), 4), fmt(r["combined_energy"], 4),
                            fmt(r["combined_relmse"], kind="e"), fmt(r["combined_block_relmse"], kind="e"),
                            fmt(r["combined_flip_hdr"], 4), fmt(r["combined_medium_energy"], 4),
                            fmt(r["combined_medium_relmse"], kind="e"),
                            fmt(r["combined_medium_block_relmse"], kind="e"), fmt(r["combined_medium_flip_hdr"], 4)]
                           for r in comp_rows],
                          "The same capture as 4b. `vs march`: the media_compensation layer against that of "
                          "iterations 2, march. `combined vs ref`: the combined picture against the Mitsuba reference "
                          "`full` (all orders), whole image and the plume (our T_cam < 0.999); the surfaces' clamped-"
                          "away light is not compensated in any row (ssbc.iterations 0, the scene's)."))
    return md


# ---------------------------------------------------------------------------------------------------------- run

def run(args, argv):
    cfg = dict(QUICK if args.quick else FULL)
    int_option(cfg, "frames", args.frames, "--frames", 1, 100)
    exe = check_exe(args.exe)
    if not SCENE.is_file():
        raise BadInput(f"{SCENE}: scene not found")
    return replace_folder(args.output, lambda tmp: build(args, argv, cfg, exe, tmp))


def build(args, argv, cfg, exe: Path, tmp: Path):
    keep = tmp / "captures"
    keep.mkdir()
    work = Path(tempfile.mkdtemp(prefix="bench_media-"))
    t0 = time.monotonic()
    defaults = registered_defaults(exe)
    missing = [k for k in EPIPOLAR_KEYS + ("avsm.resolution",) if k not in defaults]
    if missing:
        raise Failure(f"{exe}: no setting {', '.join(missing)} (a renderer without media.integrator = epipolar?)")
    missing = [k for k in ("media_compensation.iterations", "media_compensation.transmittance") if k not in defaults]
    if 4 in args.parts and missing:
        raise Failure(f"{exe}: no setting {', '.join(missing)} (a renderer without media_compensation?)")
    epi, gl, avsm, resolution, lights, frame, frame_settings, vpl_rows, comp_rows = [], {}, [], 0, 0, [], {}, [], []
    try:
        if 1 in args.parts:
            for size in cfg["sizes"]:
                rows, gl = measure_epipolar(args, cfg, exe, size, defaults, work, keep)
                epi += rows
        if 2 in args.parts:
            avsm, resolution, lights = measure_avsm(args, cfg, exe, defaults, work, keep)
        if 3 in args.parts:
            frame, frame_settings = measure_frame(args, cfg, exe, work, keep)
        if 4 in args.parts:
            vpl_rows, gl4 = measure_vpl_counts(args, cfg, exe, work, keep)
            comp_rows, gl4 = measure_compensation(args, cfg, exe, work, keep)
            gl = gl or gl4
    except (KeyError, ValueError, ZeroDivisionError, IndexError, StopIteration) as e:
        raise Failure(f"unexpected capture output: {e!r}") from None
    finally:
        shutil.rmtree(work, ignore_errors=True)
    wall = time.monotonic() - t0
    order = pass_order_or_fallback(exe, SCENE, {"media.integrator": "epipolar"})
    write_csvs(tmp, epi, avsm, frame, order)
    write_csvs_multiple(tmp, vpl_rows, comp_rows, order)
    md = (tables(cfg, epi, avsm, resolution, lights, frame, frame_settings, order, defaults)
          + tables_multiple(cfg, vpl_rows, comp_rows, order))
    head = ["# Participating media: epipolar sampling, AVSM, the frame, multiple scattering and its compensation\n",
            "Made with one command, from the repository root:\n",
            "```sh\n" + script_command("bench_media.py", argv) + "\n```\n",
            f"- GL renderer `{gl.get('renderer', '?')}` (platform `{gl.get('platform', '?')}`), {os.cpu_count()} "
            f"CPU cores, {wall:.0f} s of wall time" + (" (**--quick**: a smoke test, the numbers mean little)"
                                                         if args.quick else "") + "; parts "
            + ", ".join(str(x) for x in sorted(args.parts)) + ".",
            "- On llvmpipe absolute times say nothing about a GPU and move with the machine's load: read the "
            "ratios (each measured within one capture).",
            "- The capture scripts are in `captures/`.\n"]
    (tmp / "bench_media.md").write_text("\n".join(head + md))
    print("\n".join(md))


def parts_arg(text: str) -> set:
    try:
        parts = {int(x) for x in text.split(",") if x.strip()}
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a list of part numbers such as 1,4, got {text!r}") from None
    if not parts or not parts <= set(PARTS):
        raise argparse.ArgumentTypeError(f"parts are {', '.join(map(str, PARTS))}, got {text!r}")
    return parts


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description="participating media on cornell_smoke: 1 epipolar sampling against "
                                             "brute force (time, FLIP, relMSE at 512² and 1024²), 2 AVSM 4/8/16 nodes "
                                             "against ray-marched transmittance, 3 the frame by pass, 4 multiple "
                                             "scattering by VPL count and the cost and error of its bias compensation")
    ap.add_argument("-o", "--output", required=True, metavar="DIR")
    ap.add_argument("--exe", default=str(DEFAULT_EXE))
    ap.add_argument("--frames", type=int, metavar="N", help="timed frames per configuration (default 3, --quick 1)")
    ap.add_argument("--parts", type=parts_arg, default=set(PARTS), metavar="LIST",
                    help="the parts to run, e.g. 4 or 1,3 (default 1,2,3,4)")
    ap.add_argument("--references", default=str(ROOT / "tests" / "reference"),
                    help="the folder of the Mitsuba references (part 4: cornell_smoke.full.exr)")
    ap.add_argument("--quick", action="store_true", help="tiny images, few VPLs, one timed frame (smoke test)")
    ap.add_argument("--keep-exr", action="store_true", help="keep the EXRs in DIR/captures/<capture>/")
    args = ap.parse_args(argv)
    return run_guarded(run, args, argv, "bench_media.md")


if __name__ == "__main__":
    sys.exit(main())
