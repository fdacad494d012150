#!/usr/bin/env python3
"""Indirect light from VPLs: what it costs and what it loses, measured in one run.

    build/venv/bin/python scripts/bench_indirect.py -o DIR [--exe build/app/manylights] [--size 256x256]
                                                    [--quick] [--keep-exr]

Everything is rendered by `manylights capture` from capture scripts this script writes (a copy of each is kept in
DIR/captures/). Three measurements:

  a. cost of the VPL count: median GPU time of the frame and of every pass for 256, 1024 and 4096 VPLs on
     cornell_spot (exact visibility, 4 bounces, the default bound b = 4), with the error of the `indirect` layer
     against the 4096-VPL image (VPL noise; no ground truth at this size);
  b. interleaved sampling, k = 1, 2, 4 at 4096 VPLs (same VPLs): how much faster the vpl_gather pass and the frame
     are than k = 1 (t(1) / t(k)), and the error k adds: relMSE, mean FLIP (LDR and HDR) and the energy ratio of the
     `indirect` layer against the k = 1 image;
  c. energy lost to clamping the geometry term at b (0.1 ... 64, inf) on cornell_spot (1024 VPLs, exact visibility,
     4 bounces) and on the integrating sphere (1024 VPLs, no visibility test: inside a sphere every point sees every
     other, V = 1): sum(indirect(b)) / sum(indirect(inf)), the residual fraction sum(residual(b)) / sum(indirect(inf))
     and the closure (indirect(b) + residual(b)) / indirect(inf), which should be 1. On cornell_spot also the kept
     fraction over the concave corners (scripts/report.py's corner mask). On the sphere (radius R, albedo rho, spot
     of total power Phi) every pair of points has G = 1/(4 R^2), so the kept fraction must be min(1, 4 R^2 b), and
     the mean indirect irradiance over the covered pixels, pi * indirect / albedo, must equal the analytic
     E_k = rho Phi / (4 pi R^2) * (1 - rho^k) / (1 - rho) for k bounces (shown for k = 1 ... 4 at b = inf). On
     cornell_spot the same bounce counts give the share of indirect energy each further bounce adds.

Times are medians over timed frames after warm-up (GL timer queries). On llvmpipe (Mesa's CPU rasteriser) absolute
times say nothing about a GPU and move with the machine's load: read the ratios, which are measured within one
capture (one process, one after the other).

DIR gets bench_indirect.md (the tables, also printed to stdout), vpl_count.csv, interleave.csv, clamp.csv,
bounces.csv, time_vs_error.png and captures/ (the capture scripts, capture.json and timings.csv of each run;
the EXRs only with --keep-exr). Everything is written to a temporary folder next to DIR and renamed at the end, so a
failure leaves DIR as it was. --quick renders tiny images with few VPLs and one timed frame (the ctest
`cli.BenchIndirectQuick`): it checks that the benchmark runs, its numbers mean little.

Exit status: 0 success, 1 runtime failure (the renderer or a library failed), 2 bad input (named in one line).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from mltools.bootstrap import require
require(__name__, "numpy", "OpenEXR", "flip_evaluator", "matplotlib")

import numpy as np  # noqa: E402

import metrics  # noqa: E402
import report  # noqa: E402  (corner mask)
from mltools import DEFAULT_EXE, ROOT  # noqa: E402
from mltools.errors import BadInput, Failure, run_guarded  # noqa: E402
from mltools.folders import replace_folder  # noqa: E402
from mltools.passes import ordered_pass_names, pass_order_or_fallback  # noqa: E402
from mltools.runner import capture_layer as layer, check_exe, run_capture  # noqa: E402
from mltools.sizes import parse_size  # noqa: E402
from mltools.tables import fmt, section, write_csv  # noqa: E402

CORNELL = ROOT / "scenes" / "cornell_spot.json"
SPHERE = ROOT / "scenes" / "integrating_sphere.json"

# The two configurations. Each is a complete description of what is rendered (the capture scripts follow from it).
FULL = {
    "size": (256, 256),
    "counts": [256, 1024, 4096],        # a: VPL counts (k = 1)
    "interleave_count": 4096,           # b: VPLs of the interleaved frames
    "interleave": [1, 2, 4],            # b: k
    "timing_bound": 4,                  # a, b: the renderer's default bound
    "bounces": 4,                       # a, b, c: light bounces the VPLs carry
    "clamp_count": 1024,                # c: VPLs of the clamping frames
    "bounds": [0.1, 0.25, 1, 4, 16, 64, "inf"],
    "sphere_bounces": [1, 2, 3, 4],     # c: bounces at b = inf (the sphere: analytic E_k check)
    "warmup": 1, "frames": 3,           # a, b (c is not timed: warm-up 0, 1 frame)
}
QUICK = {
    "size": (32, 32),
    "counts": [64, 256],
    "interleave_count": 256,
    "interleave": [1, 2, 4],
    "timing_bound": 4,
    "bounces": 2,
    "clamp_count": 128,
    "bounds": [0.1, 1, "inf"],
    "sphere_bounces": [1, 2],
    "warmup": 0, "frames": 1,
}


# ------------------------------------------------------------------------------------------------------ helpers

def bound_tag(b) -> str:
    return str(b)


def bound_value(b) -> float:
    return math.inf if b == "inf" else float(b)


def load_scene(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as e:
        raise BadInput(f"{path}: cannot read the scene: {e}")


def frames_by_name(summary: dict) -> dict:
    return {fr["frame"]: fr for fr in summary["frames"]}


def image_errors(test: np.ndarray, ref: np.ndarray) -> dict:
    flip_ldr, _ = metrics.flip_eval(test, ref, hdr=False)
    flip_hdr, _ = metrics.flip_eval(test, ref, hdr=True)
    return {"relmse": metrics.relmse(test, ref), "flip_ldr": flip_ldr, "flip_hdr": flip_hdr,
            "energy_ratio": metrics.energy_ratio(test, ref)}


def spot_power(light: dict) -> float:
    """Total power of a spot light (W, mean over RGB): 2 pi I * int_0^cutoff f(theta) sin(theta) dtheta, f = 1
    inside the beam width and linear in angle to 0 at the cutoff (the scene format's falloff)."""
    intensity = float(np.mean(light["intensity"]))
    c = math.radians(light["cutoff_angle_deg"])
    b = math.radians(light.get("beam_width_deg", light["cutoff_angle_deg"]))
    inner = 1.0 - math.cos(b)
    # int_b^c (c - t) / (c - b) sin t dt = cos b - (sin c - sin b) / (c - b)   (integration by parts)
    outer = 0.0 if c - b < 1e-12 else math.cos(b) - (math.sin(c) - math.sin(b)) / (c - b)
    return 2.0 * math.pi * intensity * (inner + outer)


def sphere_parameters(scene: dict, path: Path) -> dict:
    """R, rho, Phi of the integrating sphere scene (one inward sphere, one spot light)."""
    spheres = [o for o in scene.get("objects", []) if o.get("type") == "sphere"]
    spots = [l for l in scene.get("lights", []) if l.get("type") == "spot"]
    if len(spheres) != 1 or len(spots) != 1:
        raise BadInput(f"{path}: the integrating sphere needs exactly one sphere and one spot light")
    s = spheres[0]
    scale = (s.get("transform") or {}).get("scale", 1.0)
    if isinstance(scale, list):
        if len(set(scale)) != 1:
            raise BadInput(f"{path}: /objects: the integrating sphere must be scaled uniformly")
        scale = scale[0]
    albedo = scene["materials"][s["material"]]["albedo"]
    return {"R": float(s["radius"]) * float(scale), "rho": float(np.mean(albedo)), "Phi": spot_power(spots[0])}


def analytic_irradiance(p: dict, k: int) -> float:
    rho, R, phi = p["rho"], p["R"], p["Phi"]
    return rho * phi / (4 * math.pi * R * R) * (1 - rho ** k) / (1 - rho)


# ------------------------------------------------------------------------------------------------ the captures

def base_settings(cfg, size, count, bounces, bound, visibility):
    return {"render.size": list(size), "output.exr_pixel_type": "float", "vpl_gather.enabled": True,
            "vpl_sample.count": count, "vpl_sample.bounces": bounces, "vpl_gather.bound": bound,
            "vpl_gather.visibility": visibility, "vpl_gather.interleave": 1,
            "ssbc.iterations": 0}


def timing_script(cfg, size):
    """a + b in one capture, so their times are measured one after the other by one process."""
    frames = [{"name": f"n{c}_k1", "settings": {"vpl_sample.count": c}} for c in cfg["counts"]]
    ic = cfg["interleave_count"]
    for k in cfg["interleave"]:
        name = f"n{ic}_k{k}"
        if not any(f["name"] == name for f in frames):
            frames.append({"name": name, "settings": {"vpl_sample.count": ic, "vpl_gather.interleave": k}})
    return {"version": 1, "scene": str(CORNELL),
            "settings": base_settings(cfg, size, cfg["counts"][-1], cfg["bounces"], cfg["timing_bound"], "exact"),
            "outputs": ["exr"], "layers": ["indirect"],
            "timing": {"warmup": cfg["warmup"], "frames": cfg["frames"]}, "frames": frames}


def clamp_script(cfg, size, scene: Path, visibility, extra_bounces=()):
    frames = [{"name": f"b{bound_tag(b)}", "settings": {"vpl_gather.bound": b}} for b in cfg["bounds"]]
    for k in extra_bounces:
        if k != cfg["bounces"]:
            frames.append({"name": f"k{k}_binf", "settings": {"vpl_gather.bound": "inf", "vpl_sample.bounces": k}})
    return {"version": 1, "scene": str(scene),
            "settings": base_settings(cfg, size, cfg["clamp_count"], cfg["bounces"], "inf", visibility),
            "outputs": ["exr"], "layers": ["indirect", "residual", "albedo", "normal", "depth"],
            "timing": {"warmup": 0, "frames": 1}, "frames": frames}


# ------------------------------------------------------------------------------------------------ measurements

def measure_timing(cfg, summary, folder):
    frames = frames_by_name(summary)
    ref_name = f"n{cfg['counts'][-1]}_k1"
    ref = layer(folder, frames[ref_name], "indirect")
    ic = cfg["interleave_count"]
    k1 = layer(folder, frames[f"n{ic}_k1"], "indirect")
    t_k1 = frames[f"n{ic}_k1"]
    counts, inter = [], []
    base = frames[f"n{cfg['counts'][0]}_k1"]["gpu_total_ms"]
    for c in cfg["counts"]:
        fr = frames[f"n{c}_k1"]
        img = layer(folder, fr, "indirect")
        e = image_errors(img, ref) if fr["frame"] != ref_name else {"relmse": 0.0, "flip_ldr": 0.0,
                                                                      "flip_hdr": 0.0, "energy_ratio": 1.0}
        counts.append({"count": c, "frame_ms": fr["gpu_total_ms"], "ratio": fr["gpu_total_ms"] / base,
                       "passes": fr["gpu_ms"], **e})
    for k in cfg["interleave"]:
        fr = frames[f"n{ic}_k{k}"]
        img = layer(folder, fr, "indirect")
        e = image_errors(img, k1) if k != 1 else {"relmse": 0.0, "flip_ldr": 0.0, "flip_hdr": 0.0,
                                                  "energy_ratio": 1.0}
        inter.append({"k": k, "count": ic, "frame_ms": fr["gpu_total_ms"],
                      "gather_ms": fr["gpu_ms"].get("vpl_gather", float("nan")),
                      "frame_speedup": t_k1["gpu_total_ms"] / fr["gpu_total_ms"],
                      "gather_speedup": t_k1["gpu_ms"].get("vpl_gather", float("nan"))
                      / max(fr["gpu_ms"].get("vpl_gather", float("nan")), 1e-9),
                      "passes": fr["gpu_ms"], **e})
    return counts, inter


def measure_clamp(cfg, summary, folder, scene_name, camera=None, sphere=None):
    frames = frames_by_name(summary)
    full = frames["binf"]
    ind_inf = layer(folder, full, "indirect")
    total_inf = float(ind_inf.sum())
    mask = None
    if camera is not None:
        normal = layer(folder, full, "normal")
        depth = metrics.read_exr_layer(folder / full["files"]["exr"], "depth")
        mask = report.corner_mask(normal, depth, camera)
    covered = metrics.read_exr_layer(folder / full["files"]["exr"], "depth") > 0
    rows = []
    for b in cfg["bounds"]:
        fr = frames[f"b{bound_tag(b)}"]
        ind = layer(folder, fr, "indirect")
        res = layer(folder, fr, "residual")
        kept = float(ind.sum()) / total_inf if total_inf > 0 else float("nan")
        row = {"scene": scene_name, "bound": b, "kept": kept,
               "residual": float(res.sum()) / total_inf if total_inf > 0 else float("nan"),
               "closure": float((ind + res).sum()) / total_inf if total_inf > 0 else float("nan"),
               "closure_max_abs": float(np.abs(ind + res - ind_inf).max()),
               "corner_kept": None, "corner_pixels": None, "expected_kept": None, "irradiance": None,
               "analytic": None, "irradiance_ratio": None,
               "gather_ms": fr["gpu_ms"].get("vpl_gather", float("nan"))}
        if mask is not None and mask.any():
            row["corner_kept"] = float(ind[mask].sum()) / max(float(ind_inf[mask].sum()), 1e-30)
            row["corner_pixels"] = int(mask.sum())
        if sphere is not None:
            albedo = layer(folder, fr, "albedo")
            irr = math.pi * ind[covered] / np.maximum(albedo[covered], 1e-6)
            row["expected_kept"] = min(1.0, 4 * sphere["R"] ** 2 * bound_value(b))
            row["irradiance"] = float(irr.mean())
            row["analytic"] = analytic_irradiance(sphere, cfg["bounces"])
            row["irradiance_ratio"] = row["irradiance"] / row["analytic"]
        rows.append(row)
    bounce_rows = []
    for k in cfg["sphere_bounces"]:
        fr = full if k == cfg["bounces"] else frames[f"k{k}_binf"]
        ind = layer(folder, fr, "indirect")
        row = {"k": k, "energy": float(ind.sum()) / total_inf if total_inf > 0 else float("nan")}
        if sphere is not None:
            albedo = layer(folder, fr, "albedo")
            irr = math.pi * ind[covered] / np.maximum(albedo[covered], 1e-6)
            e = analytic_irradiance(sphere, k)
            row.update({"irradiance": float(irr.mean()), "analytic": e, "ratio": float(irr.mean()) / e,
                        "rel_std": float(irr.std() / irr.mean()) if irr.mean() > 0 else float("nan")})
        bounce_rows.append(row)
    return rows, bounce_rows, (int(covered.sum()), covered.size)


# ------------------------------------------------------------------------------------------------------- output

def plot(counts, inter, cfg, path: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    ref = f"N={cfg['counts'][-1]}, k=1"
    for ax, metric, title in ((axes[0], "relmse", "relMSE"), (axes[1], "flip_hdr", "mean FLIP (HDR)")):
        for series, label, key, fmt_label in ((counts, "VPL count (k = 1)", "count", "N={}"),
                                              (inter, f"interleaved, N = {cfg['interleave_count']}", "k",
                                               "k={}")):
            pts = [r for r in series if r[metric] > 0]
            if not pts:
                continue
            ax.plot([r["frame_ms"] for r in pts], [r[metric] for r in pts], "o-", label=label, ms=5)
            for r in pts:
                ax.annotate(fmt_label.format(r[key]), (r["frame_ms"], r[metric]), textcoords="offset points",
                            xytext=(4, 3), fontsize=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("median GPU frame time (ms; llvmpipe: compare ratios)")
        ax.set_ylabel(f"{title} of indirect vs {ref}")
        ax.set_title(f"cornell_spot {cfg['size'][0]}x{cfg['size'][1]}: {title}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"time against error of the indirect layer (the {ref} image is the reference, error 0)")
    fig.savefig(path, dpi=72)
    plt.close(fig)


def tables(cfg, size, counts, inter, clamp_rows, bounce_rows, c_bounce_rows, sphere, covered, gl, order):
    md = []

    def table(title, header, body, note=None):
        md.extend(section(title, header, body, note))

    passes = ordered_pass_names(counts + inter, order)
    ic = cfg["interleave_count"]
    table(f"a. VPL count: cornell_spot {size[0]}×{size[1]}, exact visibility, {cfg['bounces']} bounces, "
          f"b = {cfg['timing_bound']}",
          ["VPLs", "frame ms", "× N=" + str(cfg["counts"][0]), "shadow_exact share", "vpl_gather share",
           f"relMSE vs N={cfg['counts'][-1]}", "FLIP LDR", "FLIP HDR", "energy"],
          [[r["count"], fmt(r["frame_ms"], 1), fmt(r["ratio"], 2),
            fmt(r["passes"].get("shadow_exact", float("nan")) / r["frame_ms"], 3),
            fmt(r["passes"].get("vpl_gather", float("nan")) / r["frame_ms"], 3),
            fmt(r["relmse"], kind="e"), fmt(r["flip_ldr"]), fmt(r["flip_hdr"]), fmt(r["energy_ratio"], 4)]
           for r in counts],
          f"Median GPU ms over {cfg['frames']} timed frames after {cfg['warmup']} warm-up; errors of the "
          f"`indirect` layer against the N = {cfg['counts'][-1]} image (VPL noise, not ground truth).")
    table("Per-pass GPU time (median ms)",
          ["frame", "total"] + passes,
          [[f"N={r['count']}, k={r.get('k', 1)}", fmt(r["frame_ms"], 1)]
           + [fmt(r["passes"].get(p, float("nan")), 2) for p in passes]
           for r in counts + [x for x in inter if x["k"] != 1]])
    table(f"b. Interleaved sampling: N = {ic} VPLs, cornell_spot {size[0]}×{size[1]}",
          ["k", "VPLs per pixel", "vpl_gather ms", "gather speed-up", "frame ms", "frame speed-up",
           "relMSE vs k=1", "FLIP LDR", "FLIP HDR", "energy vs k=1"],
          [[r["k"], ic // (r["k"] * r["k"]), fmt(r["gather_ms"], 1), fmt(r["gather_speedup"], 2),
            fmt(r["frame_ms"], 1), fmt(r["frame_speedup"], 2), fmt(r["relmse"], kind="e"), fmt(r["flip_ldr"]),
            fmt(r["flip_hdr"]), fmt(r["energy_ratio"], 4)] for r in inter],
          "Speed-up = t(k = 1) / t(k), same capture. Errors: the `indirect` layer at k against k = 1 (same VPLs), "
          "so they are what interleaving and its geometry-aware blur add.")
    cornell = [r for r in clamp_rows if r["scene"] == "cornell_spot"]
    sph = [r for r in clamp_rows if r["scene"] == "integrating_sphere"]
    table(f"c. Energy lost to clamping: cornell_spot {size[0]}×{size[1]}, N = {cfg['clamp_count']}, exact "
          f"visibility, {cfg['bounces']} bounces",
          ["b (1/m²)", "kept = Σ indirect(b) / Σ indirect(inf)", "residual fraction", "closure",
           "max |ind+res−ind(inf)|", "corner kept"],
          [[r["bound"], fmt(r["kept"], 4), fmt(r["residual"], 4), fmt(r["closure"], 5),
            fmt(r["closure_max_abs"], kind="e"), fmt(r["corner_kept"], 4)] for r in cornell],
          "closure = Σ (indirect(b) + residual(b)) / Σ indirect(inf), 1 when the residual holds exactly what "
          f"clamping removed. corner kept: the same ratio over the {cornell[0]['corner_pixels']} corner pixels "
          "(report.py's mask)." if cornell and cornell[0]["corner_pixels"] else None)
    if c_bounce_rows:
        table(f"cornell_spot, b = inf: indirect energy against the number of bounces (N = {cfg['clamp_count']})",
              ["bounces k", f"Σ indirect(k) / Σ indirect({cfg['bounces']})"],
              [[r["k"], fmt(r["energy"], 4)] for r in c_bounce_rows],
              "How much each further bounce adds (the reference `indirect` has every bounce).")
    if sphere:
        table(f"c. Energy lost to clamping: integrating sphere {size[0]}×{size[1]}, N = {cfg['clamp_count']}, "
              f"no visibility (V = 1 inside a sphere), {cfg['bounces']} bounces",
              ["b (1/m²)", "kept", "expected min(1, 4R²b)", "residual fraction", "closure", "mean E (π·ind/ρ)",
               f"analytic E_{cfg['bounces']}", "E / E_k"],
              [[r["bound"], fmt(r["kept"], 4), fmt(r["expected_kept"], 4), fmt(r["residual"], 4),
                fmt(r["closure"], 5), fmt(r["irradiance"], 4), fmt(r["analytic"], 4), fmt(r["irradiance_ratio"], 4)]
               for r in sph],
              f"R = {sphere['R']:g} m, ρ = {sphere['rho']:g}, Φ = {sphere['Phi']:.4f} W (spot: 2π I ∫ f(θ) sin θ "
              f"dθ); G = 1/(4R²) = {1 / (4 * sphere['R'] ** 2):g} for every pair of points, so b below it clamps "
              f"everything. E over the {covered[0]} covered pixels of {covered[1]}.")
        table("Integrating sphere, b = inf: mean indirect irradiance against the analytic E_k",
              ["bounces k", "mean E (π·indirect/albedo)", "analytic E_k", "ratio", "rel. std over pixels"],
              [[r["k"], fmt(r["irradiance"], 4), fmt(r["analytic"], 4), fmt(r["ratio"], 4), fmt(r["rel_std"], 4)]
               for r in bounce_rows],
              "E_k = ρΦ/(4πR²) · (1 − ρ^k)/(1 − ρ); the irradiance of light reflected at least once is the same at "
              "every point of the sphere.")
    return md


def run(args, argv):
    cfg = dict(QUICK if args.quick else FULL)
    size = parse_size(args.size) if args.size else cfg["size"]
    cfg["size"] = size
    check_exe(args.exe)
    for s in (CORNELL, SPHERE):
        if not s.is_file():
            raise BadInput(f"{s}: scene not found")
    cornell = load_scene(CORNELL)
    sphere = sphere_parameters(load_scene(SPHERE), SPHERE)
    return replace_folder(args.output, lambda tmp: build(args, argv, cfg, size, cornell, sphere, tmp))


def build(args, argv, cfg, size, cornell, sphere, tmp: Path):
    keep = tmp / "captures"
    keep.mkdir()
    work = Path(tempfile.mkdtemp(prefix="bench_indirect-"))
    t0 = time.monotonic()
    try:
        sums, folders = {}, {}
        for name, script in (("bench_timing", timing_script(cfg, size)),
                             ("bench_clamp_cornell", clamp_script(cfg, size, CORNELL, "exact", cfg["sphere_bounces"])),
                             ("bench_clamp_sphere", clamp_script(cfg, size, SPHERE, "none", cfg["sphere_bounces"]))):
            sums[name], folders[name] = run_capture(Path(args.exe), script, name, work, keep)
        counts, inter = measure_timing(cfg, sums["bench_timing"], folders["bench_timing"])
        c_rows, c_bounce_rows, _ = measure_clamp(cfg, sums["bench_clamp_cornell"], folders["bench_clamp_cornell"],
                                     "cornell_spot", camera=cornell["camera"])
        s_rows, bounce_rows, covered = measure_clamp(cfg, sums["bench_clamp_sphere"], folders["bench_clamp_sphere"],
                                                     "integrating_sphere", sphere=sphere)
        if args.keep_exr:
            for name, folder in folders.items():
                for f in folder.glob("*.exr"):
                    shutil.copy(f, keep / name / f.name)
    except (KeyError, ValueError) as e:
        raise Failure(f"unexpected capture output: {e!r}")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    wall = time.monotonic() - t0
    gl = sums["bench_timing"].get("gl", {})

    # The pass columns in the renderer's execution order for the timed frames' settings.
    order = pass_order_or_fallback(args.exe, CORNELL, timing_script(cfg, size)["settings"])
    passes = ordered_pass_names(counts + inter, order)
    write_csv(tmp / "vpl_count.csv",
              ["vpl_count", "interleave", "gpu_total_ms", "ratio_to_first"] + [f"gpu_ms.{p}" for p in passes]
              + ["relmse_vs_max_count", "flip_ldr", "flip_hdr", "energy_ratio"],
              [[r["count"], 1, r["frame_ms"], r["ratio"]] + [r["passes"].get(p) for p in passes]
               + [r["relmse"], r["flip_ldr"], r["flip_hdr"], r["energy_ratio"]] for r in counts])
    write_csv(tmp / "interleave.csv",
              ["interleave", "vpl_count", "gpu_total_ms", "vpl_gather_ms", "frame_speedup", "gather_speedup"]
              + [f"gpu_ms.{p}" for p in passes] + ["relmse_vs_k1", "flip_ldr", "flip_hdr", "energy_ratio_vs_k1"],
              [[r["k"], r["count"], r["frame_ms"], r["gather_ms"], r["frame_speedup"], r["gather_speedup"]]
               + [r["passes"].get(p) for p in passes] + [r["relmse"], r["flip_ldr"], r["flip_hdr"],
                                                         r["energy_ratio"]] for r in inter])
    write_csv(tmp / "clamp.csv",
              ["scene", "bound", "kept_fraction", "residual_fraction", "closure", "closure_max_abs",
               "corner_kept_fraction", "corner_pixels", "expected_kept_fraction", "mean_irradiance",
               "analytic_irradiance", "irradiance_ratio", "vpl_gather_ms"],
              [[r["scene"], r["bound"], r["kept"], r["residual"], r["closure"], r["closure_max_abs"],
                r["corner_kept"], r["corner_pixels"], r["expected_kept"], r["irradiance"], r["analytic"],
                r["irradiance_ratio"], r["gather_ms"]] for r in c_rows + s_rows])
    write_csv(tmp / "bounces.csv", ["scene", "bounces", "energy_vs_configured_bounces", "mean_irradiance",
                                    "analytic_irradiance", "ratio", "rel_std"],
              [["cornell_spot", r["k"], r["energy"], None, None, None, None] for r in c_bounce_rows]
              + [["integrating_sphere", r["k"], r["energy"], r["irradiance"], r["analytic"], r["ratio"],
                  r["rel_std"]] for r in bounce_rows])
    plot(counts, inter, cfg, tmp / "time_vs_error.png")

    md = tables(cfg, size, counts, inter, c_rows + s_rows, bounce_rows, c_bounce_rows, sphere, covered, gl,
                order)
    head = ["# Indirect light from VPLs: speed and error\n",
            "Made with one command, from the repository root:\n",
            "```sh\n" + " ".join(["build/venv/bin/python", "scripts/bench_indirect.py"] + argv) + "\n```\n",
            f"- GL renderer `{gl.get('renderer', '?')}` (platform `{gl.get('platform', '?')}`), {os.cpu_count()} "
            f"CPU cores, {wall:.0f} s of wall time" + (" (**--quick**: a smoke test, the numbers mean little)"
                                                         if args.quick else "") + ".",
            "- On llvmpipe absolute times say nothing about a GPU and move with the machine's load: read the "
            "ratios (measured within one capture).",
            "- The capture scripts are in `captures/`; how to read the tables: README.md, *Benchmark: indirect "
            "light*.\n",
            "![time against error](time_vs_error.png)\n"]
    text = "\n".join(head + md)
    (tmp / "bench_indirect.md").write_text(text)
    print("\n".join(md))


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description="indirect light from VPLs: cost of the VPL count and of interleaving, "
                                             "energy lost to clamping (cornell_spot, integrating sphere)")
    ap.add_argument("-o", "--output", required=True, metavar="DIR")
    ap.add_argument("--exe", default=str(DEFAULT_EXE))
    ap.add_argument("--size", metavar="WxH", help="image size (default 256x256, --quick 32x32)")
    ap.add_argument("--quick", action="store_true", help="tiny images, few VPLs, one timed frame (smoke test)")
    ap.add_argument("--keep-exr", action="store_true", help="keep the EXRs in DIR/captures/<capture>/")
    args = ap.parse_args(argv)
    return run_guarded(run, args, argv, "bench_indirect.md")


if __name__ == "__main__":
    sys.exit(main())
