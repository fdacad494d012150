#!/usr/bin/env python3
"""Screen-space bias compensation (SSBC): what its iterations cost against the gather, measured in one run.

    build/venv/bin/python scripts/bench_ssbc.py -o DIR [--exe build/app/manylights] [--size 256x256]
                                                [--frames N] [--set KEY=VALUE ...] [--quick] [--keep-exr]

On scenes/cornell_spot.json (exact visibility, 4 bounces, bound b = vpl_gather.bound = 4, interleave 1,
ssbc.max_radius 64, ssbc.refine_ratio 0.25) one `manylights capture` per VPL count (1024 and 4096) renders, from
the same VPLs, ssbc.iterations = 0 and, for each integrator (hierarchical at every pixel; hierarchical at
ssbc.scale 2, one receiver per 2×2 pixels, with the upsample's rules before 2026-12-25; hierarchical at ssbc.scale
4 with the program's default rules, what ships; hierarchical with ssbc.cull false, what the node bound saves;
brute), ssbc.iterations = 1, 2, 3. The gather is the program's default (hierarchical since 2026-12-24). --set applies a setting to every
frame (e.g. vpl_gather.hierarchical=false: SSBC's share of a frame with the full-resolution gather).
Reported for every frame:

  * the median GPU time of the `ssbc` pass (all its iterations together), of `vpl_gather` and of the frame (sum of
    the pass times), and ssbc / vpl_gather;
  * what SSBC adds to the frame, three ways: `ssbc / (frame - ssbc)` from the frame itself (the other passes do the
    same work with and without SSBC; the main figure, and the one plotted: a whole frame that runs faster or slower
    because the machine's load changed moves both parts together); `ssbc / median(frame - ssbc)`, the median over
    all timed frames of the capture (every one of them does that same work: less sensitive to a fluctuation within
    one frame, more to a drift over the run); and the measured frame time over the iterations-0 frame of the same
    capture, minus 1 (it carries all the frame-to-frame noise);
  * a noise gauge per capture: min, median and max of vpl_gather and of (frame - ssbc) over its timed frames, the
    same work every time, so their spread is the machine's;
  * patches integrated per pixel in iteration 1 (`ssbc_samples` R: mean and max over the pixels that see a
    surface) and the fraction of those pixels whose screen window was capped at ssbc.max_radius (G = 1);
  * per VPL count and iteration count, the hierarchical `compensation` layer against the brute-force one (same
    frame otherwise): relative L2 error ||h - b|| / ||b|| and energy ratio sum(h) / sum(b) over the covered pixels,
    with sum(compensation) / sum(residual) for both (the `residual` layer is the gather's own clamped-away part,
    sum rho/pi Phi/pi max(G - b, 0) V: not the same quantity as the compensation, a scale to read it against), and
    the time and samples of brute force over hierarchical.

The issue's yardstick: the SIGGRAPH 2012 course reports +26 % frame time for one iteration and +61 % for two; the
goal here is at most +30 % for two (hierarchical). The summary table checks that at both VPL counts.

What keeps the default run (256x256) to about 8-10 minutes on 2 shared llvmpipe cores: each configuration is
rendered ONCE (warm-up 0, 1 timed frame; --frames N renders N timed frames each and reports medians; brute force
with 3 iterations alone takes ~35 s a frame at 256x256, a 4096-VPL frame ~30 s without SSBC). Instead of a warm-up
per configuration each capture renders two cheap priming frames (64 VPLs: one without SSBC, one with
hierarchical SSBC, 1 iteration) before the timed frames without and with SSBC, so that every timed frame runs on
built passes, compiled shaders and allocated targets. (Switching SSBC on or off rebuilds the pass list; a change of
iterations or integrator only changes uniforms: the same programs and targets. On llvmpipe, repeating a frame
showed no first-frame effect after such a change, only the +-10 % noise of a shared machine.)

Times are GL timer-query medians. On llvmpipe (Mesa's CPU rasteriser) absolute times say nothing about a GPU and
move with the machine's load, and its cost profile is not a GPU's (vpl_sample, for one, is ~1 s of a 256x256
frame): read the ratios, each measured within one frame or one capture (one process, one frame after the other).

DIR gets bench_ssbc.md (the tables, also printed to stdout), ssbc_cost.csv, ssbc_accuracy.csv, ssbc_cost.png (when
matplotlib is there) and captures/ (the capture scripts, capture.json and timings.csv of each run; the EXRs only with
--keep-exr). Everything is written to a temporary folder next to DIR and renamed at the end, so a failure leaves DIR
as it was. --quick renders 32x32 with few VPLs and one timed frame (the ctest `cli.BenchSsbcQuick`): it checks that
the benchmark runs, its numbers mean little.

Exit status: 0 success, 1 runtime failure (the renderer or a library failed), 2 bad input (named in one line).
"""
from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from mltools.bootstrap import require
require(__name__, "numpy", "OpenEXR")   # matplotlib too when it is there (the plot is optional)

import numpy as np  # noqa: E402

from mltools import DEFAULT_EXE, ROOT  # noqa: E402
from mltools.errors import BadInput, Failure, run_guarded  # noqa: E402
from mltools.folders import replace_folder  # noqa: E402
from mltools.inputs import int_option, parse_settings  # noqa: E402
from mltools.passes import ordered_pass_names, pass_order_or_fallback  # noqa: E402
from mltools.runner import capture_layer as layer, check_exe, run_capture  # noqa: E402
from mltools.sizes import parse_size  # noqa: E402
from mltools.tables import fmt, section, write_csv  # noqa: E402

CORNELL = ROOT / "scenes" / "cornell_spot.json"
# The integrators compared (frame name -> settings): brute force is the reference of the others.
INTEGRATORS = {"hierarchical": {"ssbc.integrator": "hierarchical"},
               # ssbc.scale 2 with the upsample's rules before 2026-12-25 (every receiver on the pixel's surface,
               # values within 25 % of each other), then the program's default (scale 4, coverage 0.5, no spread test)
               "hierarchical_s2": {"ssbc.integrator": "hierarchical", "ssbc.scale": 2, "ssbc.scale_refine": 0.25,
                                   "ssbc.scale_coverage": 1.0, "ssbc.scale_band": 0},
               "hierarchical_s4": {"ssbc.integrator": "hierarchical", "ssbc.scale": 4, "ssbc.scale_refine": 1.0,
                                   "ssbc.scale_coverage": 0.5, "ssbc.scale_band": 1},
               "hierarchical_nocull": {"ssbc.integrator": "hierarchical", "ssbc.cull": False},
               "brute": {"ssbc.integrator": "brute"}}
FAST = [name for name in INTEGRATORS if name != "brute"]
COURSE = {1: 26.0, 2: 61.0}   # the course's frame time increase (%) for 1 and 2 iterations
GOAL = (2, 30.0)              # at most +30 % for two iterations

# The two configurations. Each is a complete description of what is rendered (the capture scripts follow from it).
FULL = {
    "size": (256, 256),
    "counts": [1024, 4096],         # one capture each
    "iterations": [1, 2, 3],        # per integrator; iterations 0 is rendered once per capture
    "bound": 4,
    "bounces": 4,
    "max_radius": 64,
    "refine_ratio": 0.25,
    "prime_count": 64,              # VPLs of the two priming frames (not reported)
    "frames": 1,                    # timed frames per configuration (warm-up 0: the priming frames instead)
}
QUICK = {
    "size": (32, 32),
    "counts": [64, 256],
    "iterations": [1, 2, 3],
    "bound": 4,
    "bounces": 2,
    "max_radius": 64,
    "refine_ratio": 0.25,
    "prime_count": 16,
    "frames": 1,
}


# ------------------------------------------------------------------------------------------------------ helpers

def frame_name(integrator: str, iterations: int) -> str:
    return "it0" if iterations == 0 else f"{integrator}_it{iterations}"


# ------------------------------------------------------------------------------------------------ the captures

def capture_script(cfg, size, count):
    """One capture per VPL count: priming frames, iterations 0, then each integrator x iterations (same VPLs)."""
    ssbc_layers = ["compensation", "compensation_1", "compensation_2", "ssbc_samples", "residual", "depth"]
    prime = cfg["prime_count"]
    frames = [{"name": "prime_off", "settings": {"vpl_sample.count": prime}},
              {"name": "it0", "layers": ["residual", "depth"]},
              {"name": "prime_on", "settings": {"vpl_sample.count": prime, "ssbc.iterations": 1,
                                                "ssbc.integrator": "hierarchical"}},
              {"name": "prime_s2", "settings": {"vpl_sample.count": prime, "ssbc.iterations": 1,
                                                "ssbc.integrator": "hierarchical", "ssbc.scale": 2}},
              {"name": "prime_s4", "settings": {"vpl_sample.count": prime, "ssbc.iterations": 1,
                                                "ssbc.integrator": "hierarchical", "ssbc.scale": 4}}]
    for integrator, variant in INTEGRATORS.items():
        for n in cfg["iterations"]:
            frames.append({"name": frame_name(integrator, n), "layers": ssbc_layers,
                           "settings": dict(variant, **{"ssbc.iterations": n,
                                                        "ssbc.scale": variant.get("ssbc.scale", 1),
                                                        "ssbc.cull": variant.get("ssbc.cull", True)})})
    settings = {"render.size": list(size), "output.exr_pixel_type": "float", "vpl_gather.enabled": True,
                "vpl_sample.count": count, "vpl_sample.bounces": cfg["bounces"],
                "vpl_gather.bound": cfg["bound"], "vpl_gather.visibility": "exact",
                "vpl_gather.interleave": 1, "ssbc.iterations": 0, "ssbc.max_radius": cfg["max_radius"],
                "ssbc.refine_ratio": cfg["refine_ratio"], "ssbc.scale": 1}
    settings.update(cfg.get("extra", {}))
    return {"version": 1, "scene": str(CORNELL), "settings": settings,
            "outputs": ["exr"], "layers": ["depth"],
            "timing": {"warmup": 0, "frames": cfg["frames"]}, "frames": frames}


# ------------------------------------------------------------------------------------------------ measurements

def measure(cfg, count, summary, folder):
    frames = {fr["frame"]: fr for fr in summary["frames"]}
    base = frames["it0"]
    covered = layer(folder, base, "depth") > 0
    if not covered.any():
        raise Failure(f"{folder / base['files']['exr']}: no pixel sees a surface")
    cost, images = [], {}
    base_total = base["gpu_total_ms"]
    cost.append({"count": count, "integrator": "–", "iterations": 0, "ssbc_ms": 0.0,
                 "gather_ms": base["gpu_ms"].get("vpl_gather", float("nan")), "frame_ms": base_total,
                 "ssbc_over_gather": 0.0, "added": 0.0, "increase": 0.0, "samples_mean": None,
                 "samples_max": None, "capped": None, "passes": base["gpu_ms"]})
    for integrator in INTEGRATORS:
        for n in cfg["iterations"]:
            fr = frames[frame_name(integrator, n)]
            g = fr["gpu_ms"]
            if "ssbc" not in g:
                raise Failure(f"frame {fr['name']} (ssbc.iterations = {n}): no `ssbc` pass was timed")
            ssbc, gather, total = g["ssbc"], g.get("vpl_gather", float("nan")), fr["gpu_total_ms"]
            samples = layer(folder, fr, "ssbc_samples")
            r, capped = samples[..., 0][covered], samples[..., 1][covered] > 0.5
            cost.append({"count": count, "integrator": integrator, "iterations": n, "ssbc_ms": ssbc,
                         "gather_ms": gather, "frame_ms": total, "ssbc_over_gather": ssbc / gather,
                         "added": 100.0 * ssbc / (total - ssbc), "increase": 100.0 * (total / base_total - 1.0),
                         "samples_mean": float(r.mean()), "samples_max": float(r.max()),
                         "capped": float(capped.mean()), "passes": g})
            images[(integrator, n)] = (layer(folder, fr, "compensation")[covered],
                                       layer(folder, fr, "residual")[covered])
    # Every timed frame of a capture does the same work outside `ssbc` (same VPLs, same gather): the median of
    # (frame - ssbc) over them is a steadier baseline than one frame, and their spread gauges the machine's noise.
    rest = [c["frame_ms"] - c["ssbc_ms"] for c in cost]
    gathers = [c["gather_ms"] for c in cost]
    rest_median = float(np.median(rest))
    for c in cost:
        c["added_median"] = 100.0 * c["ssbc_ms"] / rest_median
    noise = {"count": count, "frames": len(cost), "gather_min": min(gathers), "gather_max": max(gathers),
             "gather_median": float(np.median(gathers)), "rest_min": min(rest), "rest_max": max(rest),
             "rest_median": rest_median}
    accuracy = []
    for fast in FAST:
        for n in cfg["iterations"]:
            (h, res_h), (b, res_b) = images[(fast, n)], images[("brute", n)]
            norm_b = float(np.sqrt((b * b).sum()))
            ch = next(c for c in cost if c["integrator"] == fast and c["iterations"] == n)
            cb = next(c for c in cost if c["integrator"] == "brute" and c["iterations"] == n)
            accuracy.append({
                "count": count, "integrator": fast, "iterations": n,
                "rel_l2": float(np.sqrt(((h - b) ** 2).sum())) / norm_b if norm_b > 0 else float("nan"),
                "energy": float(h.sum()) / float(b.sum()) if b.sum() > 0 else float("nan"),
                "recovered_h": float(h.sum()) / float(res_h.sum()) if res_h.sum() > 0 else float("nan"),
                "recovered_b": float(b.sum()) / float(res_b.sum()) if res_b.sum() > 0 else float("nan"),
                "time_ratio": cb["ssbc_ms"] / ch["ssbc_ms"], "samples_ratio": cb["samples_mean"] / ch["samples_mean"]
                if ch["samples_mean"] else float("nan"),
                "residual_same": bool(np.array_equal(res_h, res_b))})
    return cost, accuracy, noise, int(covered.sum()), covered.size


# ------------------------------------------------------------------------------------------------------- output

def plot(cfg, cost, path: Path) -> bool:
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for count in cfg["counts"]:
        for integrator, style in (("hierarchical", "o-"), ("hierarchical_s2", "^-"), ("hierarchical_s4", "D-"),
                                  ("hierarchical_nocull", "v:"),
                                  ("brute", "s--")):
            rows = [c for c in cost if c["count"] == count and c["iterations"] == 0] + \
                   [c for c in cost if c["count"] == count and c["integrator"] == integrator]
            its = [c["iterations"] for c in rows]
            label = f"{integrator}, N = {count}"
            axes[0].plot(its, [c["ssbc_over_gather"] for c in rows], style, label=label, ms=5)
            axes[1].plot(its, [c["added"] for c in rows], style, label=label, ms=5)
    axes[1].plot(list(COURSE), list(COURSE.values()), "kx", ms=9, label="course (GPU, 2012)")
    axes[1].axhline(GOAL[1], color="grey", ls=":", label=f"goal: ≤ +{GOAL[1]:g} % at {GOAL[0]} iterations")
    axes[0].set_ylabel("ssbc / vpl_gather (GPU time)")
    axes[1].set_ylabel("frame time added: ssbc / (frame − ssbc), %")
    for ax in axes:
        ax.set_xlabel("ssbc.iterations")
        ax.set_xticks([0] + list(cfg["iterations"]))
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"SSBC cost, cornell_spot {cfg['size'][0]}x{cfg['size'][1]}, b = {cfg['bound']:g} "
                 "(llvmpipe: read ratios)")
    fig.savefig(path, dpi=72)
    plt.close(fig)
    return True


def tables(cfg, cost, accuracy, noise, covered, order):
    md = []

    def table(title, header, body, note=None):
        md.extend(section(title, header, body, note))

    size = cfg["size"]
    frames = f"{cfg['frames']} timed frame" + ("s (medians)" if cfg["frames"] > 1 else "")
    table(f"SSBC cost: cornell_spot {size[0]}×{size[1]}, b = {cfg['bound']:g}, exact visibility, "
          f"{cfg['bounces']} bounces",
          ["VPLs", "integrator", "iterations", "ssbc ms", "vpl_gather ms", "frame ms", "ssbc / gather",
           "added: this frame", "added: capture median", "frame vs it 0", "samples/px mean", "max", "capped"],
          [[c["count"], c["integrator"], c["iterations"], fmt(c["ssbc_ms"], 0), fmt(c["gather_ms"], 0),
            fmt(c["frame_ms"], 0), fmt(c["ssbc_over_gather"], 3), fmt(c["added"], 1, "%"),
            fmt(c["added_median"], 1, "%"), fmt(c["increase"], 1, "%") if c["iterations"] else "(base)",
            fmt(c["samples_mean"], 1), fmt(c["samples_max"], 0), fmt(c["capped"], 4)] for c in cost],
          f"GPU ms, {frames} per configuration after priming frames (warm-up 0), one capture per VPL count. "
          "What SSBC adds to the frame: `this frame` = ssbc / (frame − ssbc) from the frame's own pass times (the "
          "other passes are the same work with or without SSBC: the main figure, robust to the machine's load drifting "
          "over the run); `capture median` = ssbc / the median of (frame − ssbc) over the capture's timed frames "
          "(robust to a fluctuation within one frame, not to a drift); `frame vs it 0` = the measured "
          "frame time over the capture's iterations-0 frame, minus 1 (it carries all the frame-to-frame noise). "
          "Samples: `ssbc_samples` R, patches "
          f"integrated per pixel in iteration 1, over the {covered[0]} of {covered[1]} pixels that see a surface; "
          f"capped: fraction of them whose screen window hit ssbc.max_radius = {cfg['max_radius']} px.")
    table("Noise gauge: the work outside `ssbc` is the same in every timed frame of a capture",
          ["VPLs", "configurations", "vpl_gather ms: min", "median", "max", "max / min", "frame − ssbc ms: min",
           "median", "max", "max / min"],
          [[n["count"], n["frames"], fmt(n["gather_min"], 0), fmt(n["gather_median"], 0), fmt(n["gather_max"], 0),
            fmt(n["gather_max"] / n["gather_min"], 2), fmt(n["rest_min"], 0), fmt(n["rest_median"], 0),
            fmt(n["rest_max"], 0), fmt(n["rest_max"] / n["rest_min"], 2)] for n in noise],
          "Same VPLs and the same gather in every frame: the spread is the machine's (load of other processes; "
          "the renderer runs under `nice`), and bounds how far any single time above can be trusted.")
    passes = ordered_pass_names(cost, order)
    table("Per-pass GPU time (ms)",
          ["VPLs", "frame", "total"] + passes,
          [[c["count"], frame_name(c["integrator"], c["iterations"]), fmt(c["frame_ms"], 0)]
           + [fmt(c["passes"].get(p, float("nan")), 1) for p in passes] for c in cost])
    table("Hierarchical (ssbc.scale 1, 2 and 4) against brute force (the reference integrator), same frame otherwise",
          ["VPLs", "integrator", "iterations", "rel. L2 ‖h − b‖/‖b‖", "energy Σh / Σb", "Σ comp / Σ residual: hier.",
           "brute", "ssbc time brute / hier.", "samples brute / hier. (it 1)"],
          [[a["count"], a["integrator"], a["iterations"], fmt(a["rel_l2"], kind="e"), fmt(a["energy"], 4), fmt(a["recovered_h"], 4),
            fmt(a["recovered_b"], 4), fmt(a["time_ratio"], 2), fmt(a["samples_ratio"], 2)] for a in accuracy],
          "Over the covered pixels, RGB, of the `compensation` layer (sum of the iterations). `residual` is the "
          "gather's clamped-away part Σ ρ/π·Φ/π·max(G − b, 0)·V, a scale to read the compensation against (SSBC "
          "estimates the clamped energy from what the screen sees; it is not the same sum).")
    rows = []
    for count in cfg["counts"]:
        for fast in FAST:
          for n in sorted(COURSE):
            c = next((c for c in cost if c["count"] == count and c["integrator"] == fast
                      and c["iterations"] == n), None)
            if c is None:
                continue
            met = [a <= GOAL[1] for a in (c["added"], c["added_median"])]
            verdict = ("yes" if all(met) else "no" if not any(met) else "borderline") if n == GOAL[0] else "–"
            rows.append([count, fast, n, fmt(c["added"], 1, "%"), fmt(c["added_median"], 1, "%"),
                         fmt(c["increase"], 1, "%"), fmt(c["ssbc_over_gather"], 3), f"+{COURSE[n]:g} %",
                         f"≤ +{GOAL[1]:g} %" if n == GOAL[0] else "–", verdict])
    table("The issue's yardstick: hierarchical SSBC against the course",
          ["VPLs", "integrator", "iterations", "added: this frame", "added: capture median", "frame vs it 0", "ssbc / gather",
           "course", "goal", "goal met (both added)"], rows,
          "The course's figures are on a 2012 GPU with its own gather; on llvmpipe the frame's other passes weigh "
          "differently (ssbc / gather is the more portable ratio).")
    return md


def run(args, argv):
    cfg = dict(QUICK if args.quick else FULL)
    if args.size:
        cfg["size"] = parse_size(args.size)
    int_option(cfg, "frames", args.frames, "--frames", 1, 100)
    cfg["extra"] = parse_settings(args.set)
    exe = check_exe(args.exe)
    if not CORNELL.is_file():
        raise BadInput(f"{CORNELL}: scene not found")
    return replace_folder(args.output, lambda tmp: build(args, argv, cfg, exe, tmp))


def build(args, argv, cfg, exe: Path, tmp: Path):
    keep = tmp / "captures"
    keep.mkdir()
    work = Path(tempfile.mkdtemp(prefix="bench_ssbc-"))
    t0 = time.monotonic()
    cost, accuracy, noise, gl, covered = [], [], [], {}, None
    try:
        for count in cfg["counts"]:
            name = f"bench_ssbc_n{count}"
            summary, folder = run_capture(exe, capture_script(cfg, cfg["size"], count), name, work, keep)
            c, a, nz, cov_n, cov_total = measure(cfg, count, summary, folder)
            cost += c
            accuracy += a
            noise.append(nz)
            covered = (cov_n, cov_total)
            gl = gl or summary.get("gl", {})
            if args.keep_exr:
                for f in folder.glob("*.exr"):
                    shutil.copy(f, keep / name / f.name)
            shutil.rmtree(folder, ignore_errors=True)
    except (KeyError, ValueError, ZeroDivisionError, StopIteration) as e:
        raise Failure(f"unexpected capture output: {e!r}")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    wall = time.monotonic() - t0

    # The pass columns in the renderer's execution order, for a frame with SSBC on (the base settings have it off).
    settings = capture_script(cfg, cfg["size"], cfg["counts"][0])["settings"]
    order = pass_order_or_fallback(exe, CORNELL, dict(settings, **{"ssbc.iterations": 1}))
    passes = ordered_pass_names(cost, order)
    write_csv(tmp / "ssbc_cost.csv",
              ["vpl_count", "integrator", "iterations", "ssbc_ms", "vpl_gather_ms", "gpu_total_ms",
               "ssbc_over_gather", "added_percent", "added_vs_capture_median_percent", "increase_vs_it0_percent",
               "samples_mean", "samples_max", "capped_fraction"] + [f"gpu_ms.{p}" for p in passes],
              [[c["count"], "" if c["iterations"] == 0 else c["integrator"], c["iterations"], c["ssbc_ms"],
                c["gather_ms"], c["frame_ms"], c["ssbc_over_gather"], c["added"], c["added_median"], c["increase"],
                c["samples_mean"], c["samples_max"], c["capped"]] + [c["passes"].get(p) for p in passes] for c in cost])
    write_csv(tmp / "ssbc_accuracy.csv",
              ["vpl_count", "integrator", "iterations", "rel_l2_hier_vs_brute", "energy_ratio_hier_vs_brute",
               "compensation_over_residual_hier", "compensation_over_residual_brute", "ssbc_time_brute_over_hier",
               "samples_brute_over_hier"],
              [[a["count"], a["integrator"], a["iterations"], a["rel_l2"], a["energy"], a["recovered_h"], a["recovered_b"],
                a["time_ratio"], a["samples_ratio"]] for a in accuracy])
    plotted = plot(cfg, cost, tmp / "ssbc_cost.png")
    if not all(a["residual_same"] for a in accuracy):
        print("warning: the residual differs between the hierarchical and brute frames (not the same VPLs?)",
              file=sys.stderr)

    md = tables(cfg, cost, accuracy, noise, covered, order)
    head = ["# Screen-space bias compensation: cost against the gather\n",
            "Made with one command, from the repository root:\n",
            "```sh\n" + " ".join(["build/venv/bin/python", "scripts/bench_ssbc.py"] + argv) + "\n```\n",
            f"- GL renderer `{gl.get('renderer', '?')}` (platform `{gl.get('platform', '?')}`), {os.cpu_count()} "
            f"CPU cores, {wall:.0f} s of wall time" + (" (**--quick**: a smoke test, the numbers mean little)"
                                                         if args.quick else "") + ".",
            "- On llvmpipe absolute times say nothing about a GPU and move with the machine's load: read the "
            "ratios (measured within one frame or one capture).",
            "- The capture scripts are in `captures/`; how to read the tables: README.md, *Benchmark: screen-space "
            "bias compensation*.\n"]
    if plotted:
        head.append("![SSBC cost](ssbc_cost.png)\n")
    (tmp / "bench_ssbc.md").write_text("\n".join(head + md))
    print("\n".join(md))


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description="screen-space bias compensation: time of 1-3 iterations (hierarchical "
                                             "and brute force) against the gather, samples per pixel, hierarchical "
                                             "vs brute force (cornell_spot)")
    ap.add_argument("-o", "--output", required=True, metavar="DIR")
    ap.add_argument("--exe", default=str(DEFAULT_EXE))
    ap.add_argument("--size", metavar="WxH", help="image size (default 256x256, --quick 32x32)")
    ap.add_argument("--frames", type=int, metavar="N", help="timed frames per configuration (default 1)")
    ap.add_argument("--set", action="append", metavar="KEY=VALUE",
                    help="a setting for every frame, e.g. vpl_gather.hierarchical=false (repeatable)")
    ap.add_argument("--quick", action="store_true", help="tiny images, few VPLs, one timed frame (smoke test)")
    ap.add_argument("--keep-exr", action="store_true", help="keep the EXRs in DIR/captures/<capture>/")
    args = ap.parse_args(argv)
    return run_guarded(run, args, argv, "bench_ssbc.md")


if __name__ == "__main__":
    sys.exit(main())
