#!/usr/bin/env python3
"""Micro-rendered shadow maps against imperfect and exact ones: cost and agreement, measured in one run.

    build/venv/bin/python scripts/bench_micro.py -o DIR [--exe build/app/manylights] [--gpu-tests BIN] [--quick]

On scenes/cornell_spot.json (36 triangles; 1024 VPLs) and scenes/cornell_dense.json (517k triangles; 256 VPLs: its
exact maps take ~50 s a frame on llvmpipe), one `manylights capture` per scene renders from the same VPLs:

  * `exact`: vpl_gather.visibility = exact (shadow_exact: a 5-face hemicube of 32² per VPL from the real triangles);
  * `ism`: the imperfect shadow maps at their defaults (4096 points per 32² map, pull-push);
  * `micro`, `micro_cut1`, `micro_cut3`, `micro_tile64`: micro-rendering (the micro pass) at its defaults (32² maps,
    cut at 1.5 texels), cut at one and at three texels, and 64² maps.

Reported per configuration: the median GPU time of the pass that makes the maps (shadow_exact, ism or micro), its
ratio to the ISM's and the exact maps' time over it; the error of its `indirect` layer against the exact one (same
VPLs, so only visibility differs): relMSE, mean FLIP (LDR) of the indirect layer exposed to its 99th percentile,
energy ratio. With the GPU test binary (default build/tests/ml_gpu_tests; skipped when absent, or with --quick) also
the agreement per lookup: the fraction of the gather's (pixel, VPL) lookups where the maps and the exact maps agree
on lit (V ≥ 0.5) or shadowed, on 32×32 pixels × 256 VPLs (cornell_spot) and × 64 VPLs (cornell_dense), from its
tuning test IsmPassGpu.DISABLED_SettingsSweep, and against exact maps of 64² and 128² as well (the resolution's
share); and both the maps' and the exact maps' agreement with a ray cast from the receiver to the VPL through the
scene's triangles (ML_ISM_TRUTH): the exact maps are maps too, and at 32² they are themselves wrong on a few per cent
of the lookups, so a disagreement with them is not always the other maps' error (the ray cast tells which).

Then the further-bounce RSMs (vpl_sample.bounce_visibility): one more capture per scene with 4 bounces (cornell_spot
1024 VPLs, cornell_dense 256; the gather's visibility ism, the same in every frame; seeds 1, 2, 3 after priming frames
that compile the programs and build the hierarchy) renders `exact` (the maps rasterised from the split triangles),
`ism` (imperfect RSMs from 8192 points each), `micro` (micro-rendered, cut at vpl_sample.bounce_cut = 3 texels) and
`micro_cut1.5`. Reported: vpl_sample's median GPU time, the triangle maps' time over it, the flux the VPLs of bounce 2
and of bounces 2–4 carry against the triangle maps' (from the capture's `vpl_flux`: each bounce's VPLs carry their
RSMs' whole reflected flux, so this compares what the maps saw; bounce 2's sources are the same VPLs for every kind of
map), and the `indirect` layer's relMSE and energy against the triangle maps' frame.

The shadow-map tables use one bounce (vpl_sample.bounces = 1: the triangle bounce RSMs rasterise the whole scene per
source and would dominate the dense scene); 64×64 images (the maps' cost does not depend on the image). Times are medians of GL timer queries; on
llvmpipe read the ratios, each measured within one capture (one process). DIR gets bench_micro.md (also printed),
bench_micro.csv and captures/. Exit status: 0 success, 1 runtime failure, 2 bad input.
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from mltools.bootstrap import require
require(__name__, "numpy", "OpenEXR", "flip_evaluator")

import numpy as np  # noqa: E402

import metrics  # noqa: E402
from mltools import DEFAULT_EXE, ROOT  # noqa: E402
from mltools.errors import Failure, guarded  # noqa: E402
from mltools.folders import replace_folder  # noqa: E402
from mltools.runner import capture_layer as exr_layer, check_exe, run_capture  # noqa: E402
from mltools.tables import fmt as table_fmt, markdown_table, write_csv  # noqa: E402

SCENES = {"cornell_spot": ROOT / "scenes" / "cornell_spot.json", "cornell_dense": ROOT / "scenes" / "cornell_dense.json"}
CONFIGS = [
    ("exact", {"vpl_gather.visibility": "exact"}),
    ("ism", {"vpl_gather.visibility": "ism"}),
    ("micro", {"vpl_gather.visibility": "micro"}),
    ("micro_cut1", {"vpl_gather.visibility": "micro", "micro.cut": 1}),
    ("micro_cut3", {"vpl_gather.visibility": "micro", "micro.cut": 3}),
    ("micro_tile64", {"vpl_gather.visibility": "micro", "micro.tile_size": 64}),
]
PASS = {"exact": "shadow_exact", "ism": "ism"}
BOUNCE_CONFIGS = [
    ("exact", {"vpl_sample.bounce_visibility": "exact"}),
    ("ism", {"vpl_sample.bounce_visibility": "ism"}),
    ("micro", {"vpl_sample.bounce_visibility": "micro"}),
    ("micro_cut1.5", {"vpl_sample.bounce_visibility": "micro", "vpl_sample.bounce_cut": 1.5}),
]
FULL = {"size": (64, 64), "counts": {"cornell_spot": 1024, "cornell_dense": 256}, "warmup": 1, "frames": 2,
        "seeds": (1, 2, 3)}
QUICK = {"size": (16, 16), "counts": {"cornell_spot": 32, "cornell_dense": 8}, "warmup": 0, "frames": 1, "seeds": (1,)}
# Agreement runs of the GPU tests' sweep: (scene, VPLs, label, sweep items).
AGREEMENT = [
    ("cornell_spot.json", 256, "ism", "ism.pull_push=true"),
    ("cornell_spot.json", 256, "micro", "vpl_gather.visibility=micro"),
    ("cornell_spot.json", 256, "micro_cut1", "vpl_gather.visibility=micro,micro.cut=1"),
    ("cornell_spot.json", 256, "micro_cut3", "vpl_gather.visibility=micro,micro.cut=3"),
    ("cornell_spot.json", 256, "micro_tile64", "vpl_gather.visibility=micro,micro.tile_size=64"),
    ("cornell_spot.json", 256, "micro_tile64 vs exact 64²",
     "vpl_gather.visibility=micro,micro.tile_size=64,exact:shadow_exact.resolution=64"),
    ("cornell_spot.json", 256, "ism vs exact 128²", "ism.pull_push=true,exact:shadow_exact.resolution=128"),
    ("cornell_spot.json", 256, "micro_tile128 vs exact 128²",
     "vpl_gather.visibility=micro,micro.tile_size=128,exact:shadow_exact.resolution=128"),
    ("cornell_dense.json", 64, "ism", "ism.pull_push=true"),
    ("cornell_dense.json", 64, "micro", "vpl_gather.visibility=micro"),
    ("cornell_dense.json", 64, "micro_cut1", "vpl_gather.visibility=micro,micro.cut=1"),
    ("cornell_dense.json", 64, "micro_cut3", "vpl_gather.visibility=micro,micro.cut=3"),
    ("cornell_dense.json", 64, "micro_tile64", "vpl_gather.visibility=micro,micro.tile_size=64"),
    ("cornell_dense.json", 64, "micro_tile64 vs exact 64²",
     "vpl_gather.visibility=micro,micro.tile_size=64,exact:shadow_exact.resolution=64"),
    ("cornell_dense.json", 64, "micro_tile128 vs exact 128²",
     "vpl_gather.visibility=micro,micro.tile_size=128,exact:shadow_exact.resolution=128"),
]


def fmt(v, digits=3):
    return table_fmt(v, digits, "g")


def errors(folder: Path, frame: dict, ref_folder: Path, ref: dict) -> dict:
    ti, ri = exr_layer(folder, frame, "indirect")[..., :3], exr_layer(ref_folder, ref, "indirect")[..., :3]
    scale = 1.0 / max(float(np.percentile(ri, 99)), 1e-12)
    flip, _ = metrics.flip_eval(ti * scale, ri * scale, hdr=False)
    return {"relmse": metrics.relmse(ti, ri), "flip_indirect": flip, "energy_ratio": metrics.energy_ratio(ti, ri)}


def agreement(binary: Path) -> list[dict]:
    """One run of the GPU tests' sweep per scene and VPL count; the printed agreement of each item."""
    rows = []
    groups: dict[tuple[str, int], list[tuple[str, str]]] = {}
    for scene, vpls, label, item in AGREEMENT:
        groups.setdefault((scene, vpls), []).append((label, item))
    for (scene, vpls), items in groups.items():
        env = dict(os.environ, ML_ISM_SCENE=scene, ML_ISM_VPLS=str(vpls), ML_ISM_SWEEP=";".join(i for _, i in items),
                   ML_ISM_TRUTH="1")
        t0 = time.monotonic()
        p = subprocess.run([str(binary), "--gtest_also_run_disabled_tests", "--gtest_filter=IsmPassGpu.DISABLED_SettingsSweep"],
                           env=env, capture_output=True, text=True)
        if p.returncode != 0:
            raise Failure(f"{binary}: the agreement sweep failed (exit {p.returncode}):\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
        print(f"  (agreement on {scene}: {time.monotonic() - t0:.0f} s wall)", file=sys.stderr)
        found, truth = {}, {}
        for line in p.stdout.splitlines():
            m = re.match(r"(.*): agreement ([\d.]+) % \(false shadow ([\d.]+) %, leak ([\d.]+) %\) energy ([\d.]+)", line)
            if m:
                found[m.group(1)] = m
            t = re.match(r"(.*): against ray casts: maps ([\d.]+) %, exact maps ([\d.]+) %", line)
            if t:
                truth[t.group(1)] = t
        for label, item in items:
            m, t = found.get(item), truth.get(item)
            if not m or not t:
                raise Failure(f"{binary}: no agreement line for {item!r}")
            rows.append({"scene": scene.removesuffix(".json"), "vpls": vpls, "config": label,
                         "agreement": float(m.group(2)) / 100, "false_shadow": float(m.group(3)) / 100,
                         "leak": float(m.group(4)) / 100, "truth": float(t.group(2)) / 100,
                         "exact_truth": float(t.group(3)) / 100})
    return rows


def luminance(rgb) -> float:
    return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]


def bounce_maps(a, cfg, work: Path, keep: Path) -> list[dict]:
    """One capture per scene, 4 bounces: the further-bounce RSMs from triangles, points and the point hierarchy, for
    each of cfg["seeds"] (bounces 3 and 4 start from VPLs each kind of map placed differently, so one seed is noisy)."""
    rows = []
    seeds = cfg["seeds"]
    for scene_name, scene in SCENES.items():
        count = cfg["counts"][scene_name]
        settings = {"render.size": list(cfg["size"]), "vpl_sample.bounces": 4, "vpl_gather.bound": 4,
                    "vpl_gather.visibility": "ism", "light_shadow.resolution": 512, "vpl_sample.count": count,
                    "ssbc.iterations": 0}
        # Priming frames (not reported) compile the programs and build the micro hierarchy and its node data, so
        # the timed frames need no warm-up (the dense scene's triangle maps take ~15 s a frame).
        frames = [{"name": f"prime_{n}", "settings": dict(s, **{"vpl_sample.count": 8})} for n, s in BOUNCE_CONFIGS]
        frames += [{"name": f"{n}_s{seed}", "settings": dict(s, **{"vpl_sample.seed": seed})}
                   for seed in seeds for n, s in BOUNCE_CONFIGS]
        script = {"version": 1, "scene": str(scene), "settings": settings, "outputs": ["exr"],
                  "layers": ["combined", "indirect"], "timing": {"warmup": 0, "frames": 1}, "frames": frames}
        summary, folder = run_capture(a.exe, script, f"{scene_name}_{count}_bounces", work, keep)
        got = {f["name"]: f for f in summary["frames"]}

        def flux(frame, bounces):
            return sum(luminance(f) for f in frame.get("vpl_flux", [])[bounces])
        for n, _ in BOUNCE_CONFIGS:
            fs = [got[f"{n}_s{seed}"] for seed in seeds]
            refs = [got[f"exact_s{seed}"] for seed in seeds]
            ms = float(np.median([f["gpu_ms"]["vpl_sample"] for f in fs]))
            ref_ms = float(np.median([f["gpu_ms"]["vpl_sample"] for f in refs]))
            row = {"scene": scene_name, "vpls": count, "config": n, "sample_ms": ms, "exact_over": ref_ms / ms,
                   "flux_ratio": sum(flux(f, slice(1, None)) for f in fs) /
                   max(sum(flux(f, slice(1, None)) for f in refs), 1e-30),
                   "flux2_ratio": sum(flux(f, slice(1, 2)) for f in fs) / max(sum(flux(f, slice(1, 2)) for f in refs), 1e-30)}
            if n != "exact":
                e = [errors(folder, f, folder, r) for f, r in zip(fs, refs)]
                row.update(relmse=float(np.mean([x["relmse"] for x in e])),
                           energy_ratio=float(np.mean([x["energy_ratio"] for x in e])))
            rows.append(row)
            print(f"  {scene_name} {count} bounce RSMs {n}: {ms:.1f} ms", file=sys.stderr)
        shutil.rmtree(folder)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="micro-rendered vs imperfect vs exact shadow maps: cost and agreement")
    ap.add_argument("-o", "--out", required=True, type=Path)
    ap.add_argument("--exe", type=Path, default=DEFAULT_EXE)
    ap.add_argument("--gpu-tests", type=Path, default=ROOT / "build" / "tests" / "ml_gpu_tests",
                    help="the GPU test binary (its sweep measures the agreement per lookup)")
    ap.add_argument("--quick", action="store_true", help="tiny images, few VPLs, no agreement: checks that it runs")
    a = ap.parse_args(argv)
    return guarded(run, a)


def run(a):
    cfg = dict(QUICK if a.quick else FULL)
    check_exe(a.exe)
    replace_folder(a.out, lambda result: build(a, cfg, result))


def build(a, cfg, result: Path):
    work = Path(tempfile.mkdtemp(prefix=".bench_micro_", dir=result.parent))
    keep = result / "captures"
    keep.mkdir(parents=True)
    t_start = time.monotonic()
    rows = []
    try:
        for scene_name, scene in SCENES.items():
            count = cfg["counts"][scene_name]
            settings = {"render.size": list(cfg["size"]), "vpl_sample.bounces": 1, "vpl_gather.bound": 4,
                        "light_shadow.resolution": 512, "vpl_sample.count": count, "ssbc.iterations": 0}
            dense = scene_name == "cornell_dense"
            script = {"version": 1, "scene": str(scene), "settings": settings, "outputs": ["exr"],
                      "layers": ["combined", "indirect"],
                      "timing": {"warmup": 0 if dense else cfg["warmup"], "frames": 1 if dense else cfg["frames"]},
                      "frames": [{"name": n, "settings": s} for n, s in CONFIGS]}
            summary, folder = run_capture(a.exe, script, f"{scene_name}_{count}", work, keep)
            frames = {f["name"]: f for f in summary["frames"]}
            t = {n: frames[n]["gpu_ms"][PASS.get(n, "micro")] for n, _ in CONFIGS}
            for n, _ in CONFIGS:
                row = {"scene": scene_name, "vpls": count, "config": n, "maps_ms": t[n],
                       "over_ism": t[n] / t["ism"], "exact_over": t["exact"] / t[n]}
                if n != "exact":
                    row.update(errors(folder, frames[n], folder, frames["exact"]))
                rows.append(row)
                print(f"  {scene_name} {count} {n}: {t[n]:.1f} ms", file=sys.stderr)
            shutil.rmtree(folder)
        bounce_rows = bounce_maps(a, cfg, work, keep)
        agree = [] if a.quick or not a.gpu_tests.is_file() else agreement(a.gpu_tests)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    md = [f"# Micro-rendered vs imperfect vs exact shadow maps ({cfg['size'][0]}x{cfg['size'][1]}, 1 bounce, "
          f"{cfg['warmup']} warm-up + {cfg['frames']} timed frames; dense: 1 frame)\n",
          "maps ms: median GPU ms of the pass making the maps (shadow_exact, ism, micro; llvmpipe). × ISM = its time "
          "over the ISM's; exact ÷ = the exact maps' time over its. Errors of the `indirect` layer against the "
          "exact-visibility one (same VPLs): relMSE, mean FLIP (LDR) exposed to the 99th percentile, energy ratio.\n"]
    body = [[r["scene"], r["vpls"], r["config"], f"{r['maps_ms']:.1f}", fmt(r["over_ism"]), fmt(r["exact_over"]),
             fmt(r.get("relmse")), fmt(r.get("flip_indirect")), fmt(r.get("energy_ratio"), 4)] for r in rows]
    md.append(markdown_table(["scene", "VPLs", "config", "maps ms", "× ISM", "exact ÷", "relMSE", "FLIP indirect",
                              "energy"], body))
    md.append("\n## Further-bounce RSMs (vpl_sample.bounce_visibility), 4 bounces\n")
    md.append(f"Seeds {', '.join(str(x) for x in cfg['seeds'])} (vpl_sample.seed), one frame each. vpl_sample ms: "
              "median GPU ms of vpl_sample (the further-bounce RSMs and the sampling); tri ÷ = the triangle maps' "
              "time over its; flux 2 and flux 2–4: what the VPLs of bounce 2 (whose sources are the same VPLs for "
              "every kind of map) and of bounces 2 to 4 carry, summed over the seeds, over the triangle maps' "
              "(luminance); relMSE and energy of `indirect` against the triangle maps' frame, mean over the seeds.\n")
    md.append(markdown_table(["scene", "VPLs", "bounce RSMs", "vpl_sample ms", "tri ÷", "flux 2", "flux 2–4", "relMSE",
                              "energy"],
                             [[r["scene"], r["vpls"], r["config"], f"{r['sample_ms']:.1f}", fmt(r["exact_over"]),
                               fmt(r["flux2_ratio"], 4), fmt(r["flux_ratio"], 4), fmt(r.get("relmse")),
                               fmt(r.get("energy_ratio"), 4)] for r in bounce_rows]))
    if agree:
        md.append("\n## Agreement with exact visibility per lookup (V ≥ 0.5 on both sides or on neither)\n")
        md.append("32×32 pixels × 256 VPLs (cornell_spot), × 64 VPLs (cornell_dense); exact maps of 32² a face "
                  "unless \"vs exact 64²\" or \"128²\". agreement, false shadow, leak: against the exact maps. "
                  "vs ray cast: the maps against a ray cast from the receiver to the VPL through the triangles (the "
                  "visibility both kinds of map approximate); exact maps vs ray cast: the exact maps' own.\n")
        md.append(markdown_table(["scene", "VPLs", "config", "agreement", "false shadow", "leak", "vs ray cast",
                                  "exact maps vs ray cast"],
                                 [[r["scene"], r["vpls"], r["config"], f"{100 * r['agreement']:.2f} %",
                                   f"{100 * r['false_shadow']:.2f} %", f"{100 * r['leak']:.2f} %",
                                   f"{100 * r['truth']:.2f} %", f"{100 * r['exact_truth']:.2f} %"] for r in agree]))
    elif not a.quick:
        md.append(f"\n(no agreement table: {a.gpu_tests} not found)")
    md.append(f"\nWall time of the benchmark: {time.monotonic() - t_start:.0f} s.")
    text = "\n".join(md) + "\n"
    (result / "bench_micro.md").write_text(text)
    all_rows = rows + [dict(r, kind="bounce_rsm") for r in bounce_rows] + [dict(r, kind="agreement") for r in agree]
    keys = sorted({k for r in all_rows for k in r})
    write_csv(result / "bench_micro.csv", keys, [[r.get(k) for k in keys] for r in all_rows], float_format=None)
    print(text)


if __name__ == "__main__":
    sys.exit(main())
