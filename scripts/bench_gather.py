#!/usr/bin/env python3
"""The VPL gather's speed-ups against the brute-force gather they replace, measured in one run.

    build/venv/bin/python scripts/bench_gather.py -o DIR [--exe build/app/manylights] [--size 512x512]
                                                  [--counts 1024,4096] [--repeats N] [--scene S] [--quick]
                                                  [--keep-exr]

On scenes/cornell_spot.json (exact visibility, 4 bounces, interleave 1, SSBC off) one `manylights capture` per VPL
count renders the same VPLs four ways, over and over in turn (`--repeats` rounds; a round is one frame of each):

  * brute      vpl_gather.cull false, vpl_gather.hierarchical false  (every VPL at every pixel: the baseline)
  * cull       exact per-tile culling only (must give the same image)
  * hier       hierarchical shading only
  * hier+cull  both

Reported per configuration: the median over the rounds of the `vpl_gather` pass's GPU time and of the frame (sum of
the pass times), the speed-up of the gather and of the frame over brute force (the ratio of the medians, and the
median of the per-round ratios: each round renders the four one after the other, so its ratio sees the least
drift of the machine's load); the fraction of pixels shaded at each level of the hierarchy (`gather_level` R) and of
VPL-pixel pairs culled (`gather_level` G, averaged over the covered pixels); and the `indirect` layer against
brute force's: the added relMSE (mean (t − r)² / (r² + 0.01), scripts/metrics.py), HDR-FLIP and LDR-FLIP (the layer
sRGB-encoded, clamped to [0, 1]), the energy ratio and the largest absolute difference.

The issue's goal (#15): hier+cull at 512², 1024 and 4096 VPLs, ≥ 4× faster than brute force with ≤ 2e-4 added
relMSE and no visible blocks at edges (FLIP ≤ 0.02, LDR and HDR). The summary table checks it.

Times are GL timer-query values. On llvmpipe absolute times say nothing about a GPU and move with the machine's load
(the same frame has taken 2.5× longer ten minutes later): read the ratios. A capture renders four priming frames (64
VPLs, each configuration once) first so that every timed frame runs on compiled shaders and allocated targets.

DIR gets bench_gather.md (the tables, also printed), gather_cost.csv, gather_accuracy.csv, gather_levels.csv and
captures/ (the capture scripts, capture.json, timings.csv; the EXRs only with --keep-exr). Everything is written to a
temporary folder next to DIR and renamed at the end, so a failure leaves DIR as it was. --quick renders 48x48 with
few VPLs and one round (the ctest `cli.BenchGatherQuick`): it checks that the benchmark runs; its numbers mean
little, except that cull must equal brute there too (it fails if not).

Exit status: 0 success, 1 runtime failure (or culling changed the image), 2 bad input (named in one line).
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
require(__name__, "numpy", "OpenEXR", "flip_evaluator")

import numpy as np  # noqa: E402

import metrics  # noqa: E402
from mltools import DEFAULT_EXE, ROOT  # noqa: E402
from mltools.errors import BadInput, Failure, run_guarded  # noqa: E402
from mltools.folders import replace_folder  # noqa: E402
from mltools.inputs import int_option, parse_settings  # noqa: E402
from mltools.runner import capture_layer as layer, check_exe, run_capture, script_command  # noqa: E402
from mltools.sizes import parse_size  # noqa: E402
from mltools.tables import fmt, section, write_csv  # noqa: E402

CORNELL = ROOT / "scenes" / "cornell_spot.json"
CONFIGS = {
    "brute": {"vpl_gather.cull": False, "vpl_gather.hierarchical": False},
    "cull": {"vpl_gather.cull": True, "vpl_gather.hierarchical": False},
    "hier": {"vpl_gather.cull": False, "vpl_gather.hierarchical": True},
    "hier+cull": {"vpl_gather.cull": True, "vpl_gather.hierarchical": True},
}
GOAL = {"speedup": 4.0, "relmse": 2e-4, "flip": 0.02}

FULL = {"size": (512, 512), "counts": [1024, 4096], "repeats": 2, "bounces": 4, "prime_count": 64}
QUICK = {"size": (48, 48), "counts": [64], "repeats": 1, "bounces": 2, "prime_count": 16}


def frame_name(config: str, r: int) -> str:
    return f"{config.replace('+', '_')}_r{r}"


def capture_script(cfg, scene: Path, count: int, extra: dict):
    frames = [{"name": f"prime_{name.replace('+', '_')}", "settings": dict(settings, **{"vpl_sample.count": cfg["prime_count"]})}
              for name, settings in CONFIGS.items()]
    for r in range(cfg["repeats"]):
        for name, settings in CONFIGS.items():
            frames.append({"name": frame_name(name, r), "settings": dict(settings)})
    settings = {"render.size": list(cfg["size"]), "output.exr_pixel_type": "float", "vpl_gather.enabled": True,
                "vpl_sample.count": count, "vpl_sample.bounces": cfg["bounces"], "vpl_gather.visibility": "exact",
                "vpl_gather.interleave": 1, "ssbc.iterations": 0}
    settings.update(extra)
    return {"version": 1, "scene": str(scene), "settings": settings, "outputs": ["exr"],
            "layers": ["indirect", "gather_level", "depth"], "timing": {"warmup": 0, "frames": 1},
            "frames": frames}


def measure(cfg, count, summary, folder):
    frames = {fr["frame"]: fr for fr in summary["frames"]}
    first = frames[frame_name("brute", 0)]
    covered = layer(folder, first, "depth") > 0
    if not covered.any():
        raise Failure(f"{folder / first['files']['exr']}: no pixel sees a surface")
    ref = layer(folder, first, "indirect")[..., :3]
    cost, accuracy, levels = [], [], []
    times = {name: [] for name in CONFIGS}
    for r in range(cfg["repeats"]):
        for name in CONFIGS:
            fr = frames[frame_name(name, r)]
            times[name].append((fr["gpu_ms"].get("vpl_gather", float("nan")), fr["gpu_total_ms"]))
    for name in CONFIGS:
        g = np.array([t[0] for t in times[name]])
        f = np.array([t[1] for t in times[name]])
        gb = np.array([t[0] for t in times["brute"]])
        fb = np.array([t[1] for t in times["brute"]])
        fr = frames[frame_name(name, 0)]
        img = layer(folder, fr, "indirect")[..., :3]
        lev = layer(folder, fr, "gather_level")
        level, culled = lev[..., 0][covered], lev[..., 1][covered]
        if not np.isfinite(img).all():
            raise Failure(f"{folder / fr['files']['exr']}: non-finite values in `indirect`")
        flip_hdr = metrics.flip_mean(img, ref, hdr=True)
        flip_ldr = metrics.flip_mean(img, ref, hdr=False)
        cost.append({"count": count, "config": name, "gather_ms": float(np.median(g)),
                     "frame_ms": float(np.median(f)), "gather_x": float(np.median(gb) / np.median(g)),
                     "gather_x_rounds": float(np.median(gb / g)), "frame_x": float(np.median(fb) / np.median(f)),
                     "frame_x_rounds": float(np.median(fb / f)), "gather_min": float(g.min()),
                     "gather_max": float(g.max()), "culled": float(culled.mean())})
        accuracy.append({"count": count, "config": name, "relmse": metrics.relmse(img, ref, covered),
                         "flip_hdr": flip_hdr, "flip_ldr": flip_ldr,
                         "energy": metrics.energy_ratio(img, ref, covered),
                         "maxabs": metrics.max_abs_diff(img, ref, covered), "refmax": float(ref[covered].max())})
        row = {"count": count, "config": name}
        for lv in range(5):
            row[f"level{lv}"] = float((np.rint(level) == lv).mean())
        levels.append(row)
    return cost, accuracy, levels, int(covered.sum()), covered.size


def tables(cfg, cost, accuracy, levels, covered):
    md = []
    size = cfg["size"]
    md += section(f"Gather cost: {size[0]}×{size[1]}, exact visibility, {cfg['bounces']} bounces, interleave 1",
                  ["VPLs", "config", "vpl_gather ms", "frame ms", "gather speed-up", "per round", "frame speed-up",
                   "per round", "gather ms min", "max", "VPL-pixel pairs culled"],
                  [[c["count"], c["config"], fmt(c["gather_ms"], 0), fmt(c["frame_ms"], 0), fmt(c["gather_x"], 2),
                    fmt(c["gather_x_rounds"], 2), fmt(c["frame_x"], 2), fmt(c["frame_x_rounds"], 2),
                    fmt(c["gather_min"], 0), fmt(c["gather_max"], 0), fmt(c["culled"], 3)] for c in cost],
                  f"GPU ms, medians over {cfg['repeats']} round(s), each round one frame of every configuration in "
                  "turn (same VPLs). Speed-up: brute's median over the configuration's; `per round`: the median of "
                  "the ratios within a round. Culled: the `gather_level` G channel (fraction of VPL slots skipped "
                  f"for the pixel's 16×16 tile) averaged over the {covered[0]} of {covered[1]} pixels that see a "
                  "surface; for hier configurations it is the full-resolution tiles' figure.")
    md += section("Accuracy: the `indirect` layer against brute force's (same VPLs)",
                  ["VPLs", "config", "relMSE", "HDR-FLIP", "LDR-FLIP", "energy", "max |Δ|"],
                  [[a["count"], a["config"], fmt(a["relmse"], kind="e"), fmt(a["flip_hdr"], 4),
                    fmt(a["flip_ldr"], 4), fmt(a["energy"], 4), fmt(a["maxabs"], kind="e")] for a in accuracy],
                  "relMSE over the covered pixels (ε 0.01), FLIP over the whole image. cull must be 0 everywhere.")
    md += section("Where the hierarchy shaded (fraction of covered pixels by the level they took their light from)",
                  ["VPLs", "config", "level 0 (pixel)", "1 (2×2)", "2 (4×4)", "3 (8×8)", "4 (16×16)"],
                  [[lv["count"], lv["config"]] + [fmt(lv[f"level{k}"], 3) for k in range(5)] for lv in levels])
    rows = []
    for count in cfg["counts"]:
        c = next(c for c in cost if c["count"] == count and c["config"] == "hier+cull")
        a = next(a for a in accuracy if a["count"] == count and a["config"] == "hier+cull")
        met = (min(c["gather_x"], c["gather_x_rounds"]) >= GOAL["speedup"] and a["relmse"] <= GOAL["relmse"]
               and max(a["flip_ldr"], a["flip_hdr"]) <= GOAL["flip"])
        rows.append([count, fmt(c["gather_x"], 2), fmt(c["gather_x_rounds"], 2), fmt(a["relmse"], kind="e"),
                     fmt(max(a["flip_ldr"], a["flip_hdr"]), 4), "yes" if met else "no"])
    md += section("The issue's goal: hier+cull ≥ 4× faster than brute force, relMSE ≤ 2e-4, FLIP ≤ 0.02",
                  ["VPLs", "gather speed-up", "per round", "relMSE", "FLIP (worse of LDR, HDR)", "goal met"], rows)
    return md


def run(args, argv):
    cfg = dict(QUICK if args.quick else FULL)
    if args.size:
        cfg["size"] = parse_size(args.size)
    if args.counts:
        try:
            cfg["counts"] = [int(x) for x in args.counts.split(",")]
        except ValueError:
            raise BadInput(f"command line: --counts: {args.counts!r}: expected comma-separated integers") from None
        if not all(1 <= n <= 16384 for n in cfg["counts"]):
            raise BadInput(f"command line: --counts: {args.counts}: each must be in [1, 16384]")
    int_option(cfg, "repeats", args.repeats, "--repeats", 1, 20)
    scene = Path(args.scene) if args.scene else CORNELL
    if not scene.is_file():
        raise BadInput(f"{scene}: scene not found (--scene)")
    extra = parse_settings(args.set)
    exe = check_exe(args.exe)
    return replace_folder(args.output, lambda tmp: build(args, argv, cfg, exe, scene, extra, tmp))


def build(args, argv, cfg, exe: Path, scene: Path, extra: dict, tmp: Path):
    keep = tmp / "captures"
    keep.mkdir()
    work = Path(tempfile.mkdtemp(prefix="bench_gather-"))
    t0 = time.monotonic()
    cost, accuracy, levels, gl, covered = [], [], [], {}, None
    try:
        for count in cfg["counts"]:
            name = f"bench_gather_n{count}"
            summary, folder = run_capture(exe, capture_script(cfg, scene, count, extra), name, work, keep)
            c, a, lv, cov_n, cov_total = measure(cfg, count, summary, folder)
            cost += c
            accuracy += a
            levels += lv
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
    write_csv(tmp / "gather_cost.csv",
              ["vpl_count", "config", "vpl_gather_ms", "gpu_total_ms", "gather_speedup", "gather_speedup_rounds",
               "frame_speedup", "frame_speedup_rounds", "vpl_gather_ms_min", "vpl_gather_ms_max", "culled_fraction"],
              [[c["count"], c["config"], c["gather_ms"], c["frame_ms"], c["gather_x"], c["gather_x_rounds"],
                c["frame_x"], c["frame_x_rounds"], c["gather_min"], c["gather_max"], c["culled"]] for c in cost])
    write_csv(tmp / "gather_accuracy.csv",
              ["vpl_count", "config", "relmse_vs_brute", "flip_hdr", "flip_ldr", "energy_ratio", "max_abs_diff"],
              [[a["count"], a["config"], a["relmse"], a["flip_hdr"], a["flip_ldr"], a["energy"], a["maxabs"]]
               for a in accuracy])
    write_csv(tmp / "gather_levels.csv", ["vpl_count", "config"] + [f"level{k}" for k in range(5)],
              [[lv["count"], lv["config"]] + [lv[f"level{k}"] for k in range(5)] for lv in levels])
    md = tables(cfg, cost, accuracy, levels, covered)
    head = ["# The VPL gather: culling and hierarchical shading against brute force\n",
            "Made with one command, from the repository root:\n",
            "```sh\n" + script_command("bench_gather.py", argv) + "\n```\n",
            f"- GL renderer `{gl.get('renderer', '?')}` (platform `{gl.get('platform', '?')}`), {os.cpu_count()} "
            f"CPU cores, {wall:.0f} s of wall time" + (" (**--quick**: a smoke test, the numbers mean little)"
                                                         if args.quick else "") + ".",
            "- How to read the tables: README.md, *Benchmark: the gather*.\n"]
    (tmp / "bench_gather.md").write_text("\n".join(head + md))
    print("\n".join(md))
    bad = [a for a in accuracy if a["config"] == "cull" and a["maxabs"] > 1e-5 * a["refmax"]]
    if bad:
        raise Failure(f"culling changed the image: max |Δ| {bad[0]['maxabs']:.3g} at {bad[0]['count']} VPLs")


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description="the VPL gather: brute force, exact per-tile culling, hierarchical "
                                             "shading and both, time and error against brute force")
    ap.add_argument("-o", "--output", required=True, metavar="DIR")
    ap.add_argument("--exe", default=str(DEFAULT_EXE))
    ap.add_argument("--scene", help="scene (default scenes/cornell_spot.json)")
    ap.add_argument("--size", metavar="WxH", help="image size (default 512x512, --quick 48x48)")
    ap.add_argument("--counts", metavar="N,N", help="VPL counts, one capture each (default 1024,4096)")
    ap.add_argument("--repeats", type=int, metavar="N", help="rounds of the four configurations (default 2)")
    ap.add_argument("--set", action="append", metavar="KEY=VALUE", help="a setting for every frame (repeatable)")
    ap.add_argument("--quick", action="store_true", help="tiny images, few VPLs, one round (smoke test)")
    ap.add_argument("--keep-exr", action="store_true", help="keep the EXRs in DIR/captures/<capture>/")
    args = ap.parse_args(argv)
    return run_guarded(run, args, argv, "bench_gather.md")


if __name__ == "__main__":
    sys.exit(main())
