#!/usr/bin/env python3
"""Imperfect shadow maps against exact shadow maps: cost and error, measured in one run.

    build/venv/bin/python scripts/bench_ism.py -o DIR [--exe build/app/manylights] [--size 128x128] [--quick]

For 256, 1024 and 4096 VPLs on scenes/cornell_spot.json (36 triangles) and scenes/cornell_dense.json (517k
triangles), one `manylights capture` per (scene, VPL count) renders, from the same VPLs:

  * `exact`: vpl_gather.visibility = exact (shadow_exact: a 5-face hemicube per VPL from the real triangles);
  * `ism_p<P>` and `ism_p<P>_raw` for ism.points_per_map P = 1024, 4096, 8192, 16384, with and without pull-push;
  * at 1024 VPLs and P = 4096 also `ism_p4096_raster` (ism.splat = raster instead of the default compute).

Reported: the median GPU time of the `ism` pass (generation: splat + pull-push) and of `shadow_exact`, their ratio
t(exact) / t(ism), and the error of the ISM `indirect` layer against the exact one (same VPLs, so only visibility
differs): relMSE, mean FLIP (LDR) of the indirect layer exposed so that the exact image's 99th percentile is 1, mean
FLIP (LDR) of the `combined` image as the viewer sees it, and the energy ratio. Also the ISM time on the dense
scene over that on cornell_spot (the claim: nearly independent of the triangle count).

What is reduced so that the whole run takes ~15 minutes on 2 llvmpipe cores (stated in the output too): images are
128x128 (visibility cost does not depend on the image); one bounce (vpl_sample.bounces = 1: further-bounce RSMs
rasterise the whole scene per source and would dominate the dense scene); the exact maps of the dense scene are
rendered once (no warm-up: ~35 s per 256 VPLs on llvmpipe) and not at all for 4096 VPLs (~10 minutes a frame): there
the table shows ISM times only, and the exact time extrapolated linearly from 1024 VPLs is marked "~".

Times are medians of GL timer queries. On llvmpipe absolute times say nothing about a GPU: read the ratios, each
measured within one capture (one process). DIR gets bench_ism.md (also printed), bench_ism.csv and captures/.
Exit status: 0 success, 1 runtime failure, 2 bad input.
"""
from __future__ import annotations

import argparse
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
from mltools.errors import guarded  # noqa: E402
from mltools.folders import replace_folder  # noqa: E402
from mltools.runner import capture_layer as exr_layer, check_exe, run_capture  # noqa: E402
from mltools.sizes import parse_size  # noqa: E402
from mltools.tables import fmt as table_fmt, markdown_table, write_csv  # noqa: E402

SCENES = {"cornell_spot": ROOT / "scenes" / "cornell_spot.json", "cornell_dense": ROOT / "scenes" / "cornell_dense.json"}

FULL = {"size": (128, 128), "counts": [256, 1024, 4096], "points": [1024, 4096, 8192, 16384],
        "exact_max_count": {"cornell_spot": 4096, "cornell_dense": 1024}, "warmup": 1, "frames": 2,
        "splat_count": 1024}
QUICK = {"size": (24, 24), "counts": [64], "points": [1024, 4096],
         "exact_max_count": {"cornell_spot": 64, "cornell_dense": 0}, "warmup": 0, "frames": 1, "splat_count": 64}


def errors(folder: Path, frame: dict, ref_folder: Path, ref: dict) -> dict:
    ti, ri = exr_layer(folder, frame, "indirect")[..., :3], exr_layer(ref_folder, ref, "indirect")[..., :3]
    tc, rc = exr_layer(folder, frame, "combined")[..., :3], exr_layer(ref_folder, ref, "combined")[..., :3]
    scale = 1.0 / max(float(np.percentile(ri, 99)), 1e-12)
    flip_ind, _ = metrics.flip_eval(ti * scale, ri * scale, hdr=False)
    flip_comb, _ = metrics.flip_eval(tc, rc, hdr=False)
    return {"relmse": metrics.relmse(ti, ri), "flip_indirect": flip_ind, "flip_combined": flip_comb,
            "energy_ratio": metrics.energy_ratio(ti, ri)}


def fmt(v, digits=3):
    return table_fmt(v, digits, "g")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="imperfect vs exact shadow maps: generation time and indirect error")
    ap.add_argument("-o", "--out", required=True, type=Path)
    ap.add_argument("--exe", type=Path, default=DEFAULT_EXE)
    ap.add_argument("--size", default=None, help="WxH (default 128x128)")
    ap.add_argument("--quick", action="store_true", help="tiny images, few VPLs: checks that the benchmark runs")
    a = ap.parse_args(argv)
    return guarded(run, a)


def run(a):
    cfg = dict(QUICK if a.quick else FULL)
    if a.size:
        cfg["size"] = parse_size(a.size)
    check_exe(a.exe)
    replace_folder(a.out, lambda result: build(a, cfg, result))


def build(a, cfg, result: Path):
    work = Path(tempfile.mkdtemp(prefix=".bench_ism_", dir=result.parent))
    keep = result / "captures"
    keep.mkdir(parents=True)
    t_start = time.monotonic()
    rows = []
    common = {"render.size": list(cfg["size"]), "vpl_sample.bounces": 1, "vpl_gather.bound": 4,
              "light_shadow.resolution": 512, "ssbc.iterations": 0}
    try:
        for scene_name, scene in SCENES.items():
            for count in cfg["counts"]:
                settings = dict(common, **{"vpl_sample.count": count})
                exact = None
                if count <= cfg["exact_max_count"][scene_name]:
                    dense = scene_name == "cornell_dense"
                    script = {"version": 1, "scene": str(scene), "settings": settings, "outputs": ["exr"],
                              "layers": ["combined", "indirect"],
                              "timing": {"warmup": 0 if dense else cfg["warmup"], "frames": 1 if dense else cfg["frames"]},
                              "frames": [{"name": "exact", "settings": {"vpl_gather.visibility": "exact"}}]}
                    summary, folder = run_capture(a.exe, script, f"{scene_name}_{count}_exact", work, keep)
                    exact = (summary["frames"][0], folder)
                frames = []
                for p in cfg["points"]:
                    for pp in (True, False):
                        frames.append({"name": f"ism_p{p}" + ("" if pp else "_raw"),
                                       "settings": {"vpl_gather.visibility": "ism", "ism.points_per_map": p,
                                                    "ism.pull_push": pp}})
                if count == cfg["splat_count"]:
                    frames.append({"name": "ism_p4096_raster", "settings": {"vpl_gather.visibility": "ism",
                                                                            "ism.points_per_map": 4096,
                                                                            "ism.splat": "raster"}})
                script = {"version": 1, "scene": str(scene), "settings": settings, "outputs": ["exr"],
                          "layers": ["combined", "indirect"],
                          "timing": {"warmup": cfg["warmup"], "frames": cfg["frames"]}, "frames": frames}
                summary, folder = run_capture(a.exe, script, f"{scene_name}_{count}_ism", work, keep)
                t_exact = exact[0]["gpu_ms"].get("shadow_exact") if exact else None
                for fr in summary["frames"]:
                    t_ism = fr["gpu_ms"]["ism"]
                    row = {"scene": scene_name, "vpls": count, "config": fr["name"],
                           "points_per_map": int(fr["name"].split("_p")[1].split("_")[0]),
                           "pull_push": not fr["name"].endswith("_raw"),
                           "splat": "raster" if fr["name"].endswith("_raster") else "compute",
                           "ism_ms": t_ism, "exact_ms": t_exact, "gather_ms": fr["gpu_ms"]["vpl_gather"],
                           "speedup": (t_exact / t_ism) if t_exact else None}
                    if exact:
                        row.update(errors(folder, fr, exact[1], exact[0]))
                    rows.append(row)
                    print(f"  {scene_name} {count} {fr['name']}: ism {t_ism:.1f} ms, exact {fmt(t_exact)} ms",
                          file=sys.stderr)
                shutil.rmtree(folder)
                if exact:
                    shutil.rmtree(exact[1])
        # Extrapolated exact times where the exact maps were skipped (linear in the VPL count).
        for r in rows:
            if r["exact_ms"] is None:
                known = [x for x in rows if x["scene"] == r["scene"] and x["exact_ms"]]
                if known:
                    base = max(known, key=lambda x: x["vpls"])
                    r["exact_ms_extrapolated"] = base["exact_ms"] * r["vpls"] / base["vpls"]
                    r["speedup_extrapolated"] = r["exact_ms_extrapolated"] / r["ism_ms"]
    finally:
        shutil.rmtree(work, ignore_errors=True)
    md = [f"# Imperfect vs exact shadow maps ({cfg['size'][0]}x{cfg['size'][1]}, 1 bounce, "
          f"{cfg['warmup']} warm-up + {cfg['frames']} timed frames; dense exact: 1 frame)\n",
          "Times: median GPU ms (GL timer queries, llvmpipe). speedup = t(shadow_exact) / t(ism). Errors of the "
          "ISM `indirect` layer against the exact-visibility one (same VPLs): relMSE, mean FLIP (LDR) of the "
          "indirect layer exposed to its 99th percentile, mean FLIP (LDR) of `combined`, energy ratio. "
          "\"~\": exact maps not rendered (too slow on llvmpipe), time extrapolated linearly from 1024 VPLs.\n"]
    body = []
    for r in rows:
        ex = fmt(r["exact_ms"], 4) if r["exact_ms"] else ("~" + fmt(r.get("exact_ms_extrapolated"), 4)
                                                           if r.get("exact_ms_extrapolated") else "–")
        sp = fmt(r["speedup"], 3) if r["speedup"] else ("~" + fmt(r.get("speedup_extrapolated"), 3)
                                                        if r.get("speedup_extrapolated") else "–")
        body.append([r["scene"], r["vpls"], r["config"], f"{r['ism_ms']:.1f}", ex, sp, fmt(r.get("relmse")),
                     fmt(r.get("flip_indirect")), fmt(r.get("flip_combined")), fmt(r.get("energy_ratio"), 4)])
    md.append(markdown_table(["scene", "VPLs", "config", "ism ms", "exact ms", "speedup", "relMSE", "FLIP indirect",
                              "FLIP combined", "energy"], body))
    md.append("\n## ISM cost against the triangle count (same settings, t(dense) / t(cornell_spot))\n")
    body = []
    for r in rows:
        if r["scene"] != "cornell_spot":
            continue
        d = [x for x in rows if x["scene"] == "cornell_dense" and x["vpls"] == r["vpls"] and x["config"] == r["config"]]
        if d:
            body.append([r["vpls"], r["config"], f"{r['ism_ms']:.1f}", f"{d[0]['ism_ms']:.1f}",
                         f"{d[0]['ism_ms'] / r['ism_ms']:.2f}"])
    md.append(markdown_table(["VPLs", "config", "ism ms cornell_spot", "ism ms cornell_dense", "ratio"], body))
    md.append(f"\nWall time of the benchmark: {time.monotonic() - t_start:.0f} s.")
    text = "\n".join(md) + "\n"
    (result / "bench_ism.md").write_text(text)
    keys = sorted({k for r in rows for k in r})
    # Every digit of each value, as measured (an absent one empty).
    write_csv(result / "bench_ism.csv", keys, [[r.get(k) for k in keys] for r in rows], float_format=None)
    print(text)


if __name__ == "__main__":
    sys.exit(main())
