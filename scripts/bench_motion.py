#!/usr/bin/env python3
"""What a frame costs when the camera, a light or an object moves (render.incremental), pass by pass, in one run.

    build/venv/bin/python scripts/bench_motion.py -o DIR [--exe build/app/manylights] [--size 256x256] [--quick]

From scenes/cornell_spot.json (1024 VPLs, 4 bounces: the defaults) four animated variants are made, each moving one
thing over its keys: `still` (nothing), `camera` (the camera dollies and turns), `light` (the spot circles the
ceiling, as scenes/cornell_spot_circling.json), `object` (the short box slides and turns). Each is captured as a
sequence of frames with render.incremental on: the first frame runs every pass, every later one only what the
motion changes (camera: the passes that see the camera; light or object: everything, the objects' ISM points
moved from their stored triangles and barycentrics). `full` is the `light` sequence with render.incremental off,
every pass every frame. All with exact visibility and again with vpl_gather.visibility = ism.

Reported: per pass, the median GPU ms over the frames after the first (0 where a pass did not run), the frame's total
and its share of the full frame. On llvmpipe read the ratios. DIR gets bench_motion.md (also printed), bench_motion.csv
and captures/. Exit status: 0 success, 1 runtime failure, 2 bad input.
"""
from __future__ import annotations

import argparse
import json
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

from mltools import DEFAULT_EXE, ROOT  # noqa: E402
from mltools.errors import guarded  # noqa: E402
from mltools.folders import replace_folder  # noqa: E402
from mltools.runner import check_exe, run_capture  # noqa: E402
from mltools.sizes import parse_size  # noqa: E402
from mltools.tables import markdown_table, write_csv  # noqa: E402

BASE = ROOT / "scenes" / "cornell_spot.json"
CIRCLING = ROOT / "scenes" / "cornell_spot_circling.json"
MOTIONS = ["still", "camera", "light", "object", "full"]
VISIBILITY = ["exact", "ism"]
FULL = {"size": (256, 256), "vpls": 1024, "fps": 10, "frames": 4}
QUICK = {"size": (24, 24), "vpls": 32, "fps": 10, "frames": 3}


def variant(motion: str) -> dict:
    """cornell_spot with one thing animated (still: nothing; full: the light, rendered without render.incremental)."""
    scene = json.loads(BASE.read_text())
    if motion == "camera":
        scene["camera"]["animation"] = {
            "position": {"keys": [{"time": 0, "value": [0, 1, 3.9]}, {"time": 1, "value": [0.6, 1.25, 3.5]}]},
            "target": {"keys": [{"time": 0, "value": [0, 1, 0]}, {"time": 1, "value": [0.1, 0.9, 0]}]}}
    elif motion in ("light", "full"):
        scene["lights"] = json.loads(CIRCLING.read_text())["lights"]
    elif motion == "object":
        box = next(o for o in scene["objects"] if o.get("name") == "short_box")
        box.pop("transform")
        box["animation"] = {"transform": {"keys": [
            {"time": 0, "value": {"translate": [0.35, 0.3, 0.35], "rotate_deg": [0, 1, 0, -18]}},
            {"time": 1, "value": {"translate": [0.15, 0.3, 0.45], "rotate_deg": [0, 1, 0, 30]}}]}}
    return scene


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="per-pass frame cost by kind of motion, with render.incremental")
    ap.add_argument("-o", "--out", required=True, type=Path)
    ap.add_argument("--exe", type=Path, default=DEFAULT_EXE)
    ap.add_argument("--size", type=lambda s: parse_size(s, "--size"), default=None, help="WxH (default 256x256)")
    ap.add_argument("--quick", action="store_true", help="tiny images, few VPLs: checks that it runs")
    a = ap.parse_args(argv)
    return guarded(run, a)


def run(a):
    cfg = dict(QUICK if a.quick else FULL)
    if a.size:
        cfg["size"] = a.size
    check_exe(a.exe)
    replace_folder(a.out, lambda result: build(a, cfg, result))


def build(a, cfg, result: Path):
    work = Path(tempfile.mkdtemp(prefix=".bench_motion_", dir=result.parent))
    keep = result / "captures"
    keep.mkdir(parents=True)
    t_start = time.monotonic()
    rows, passes = [], []
    try:
        for vis in VISIBILITY:
            for motion in MOTIONS:
                scene_file = work / f"{motion}.json"
                scene_file.write_text(json.dumps(variant(motion), indent=1))
                settings = {"render.size": list(cfg["size"]), "vpl_sample.count": cfg["vpls"],
                            "vpl_gather.visibility": vis, "render.incremental": motion != "full",
                            "ssbc.iterations": 0}
                script = {"version": 1, "scene": str(scene_file), "settings": settings, "outputs": ["stats"],
                          "sequence": {"from": 0, "to": cfg["frames"] / cfg["fps"], "fps": cfg["fps"], "mp4": False}}
                summary, folder = run_capture(a.exe, script, f"{vis}_{motion}", work, keep)
                later = summary["frames"][1:]
                row = {"visibility": vis, "motion": motion}
                for f in later:
                    for p in f["gpu_ms"]:
                        if p not in passes:
                            passes.append(p)
                for p in passes:
                    row[p] = statistics.median(f["gpu_ms"].get(p, 0.0) for f in later)
                row["total"] = statistics.median(f["gpu_total_ms"] for f in later)
                row["cpu"] = statistics.median(f["cpu_frame_ms"] for f in later)
                rows.append(row)
                print(f"  {vis} {motion}: {row['total']:.1f} ms", file=sys.stderr)
                shutil.rmtree(folder)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    for r in rows:
        full = next(x for x in rows if x["visibility"] == r["visibility"] and x["motion"] == "full")
        r["of_full"] = r["total"] / full["total"] if full["total"] > 0 else float("nan")
    header = ["visibility", "pass"] + MOTIONS
    body = []
    for vis in VISIBILITY:
        by = {r["motion"]: r for r in rows if r["visibility"] == vis}
        for p in passes + ["total", "of_full", "cpu"]:
            vals = [by[m].get(p, 0.0) for m in MOTIONS]
            if p in passes and not any(vals):
                continue
            fmtv = (lambda v: f"{v:.2f}") if p == "of_full" else (lambda v: f"{v:.1f}" if v else "–")
            label = {"of_full": "**share of full**", "total": "**total**", "cpu": "CPU frame ms"}.get(p, p)
            body.append([vis, label]
                        + [fmtv(v) for v in vals])
    md = [f"# Frame cost by motion ({cfg['size'][0]}x{cfg['size'][1]}, {cfg['vpls']} VPLs, 4 bounces, "
          f"render.incremental; median GPU ms over frames 2..{cfg['frames']})\n",
          "still: nothing moves; camera / light / object: that one moves each frame; full: the light moving with "
          "render.incremental off (every pass every frame). – : the pass did not run. CPU frame ms: the frame's wall "
          "time on the CPU, waiting for the GPU included (posing the scene, the ISM points' new positions).\n",
          markdown_table(header, body),
          f"\n({time.monotonic() - t_start:.0f} s; `build/venv/bin/python scripts/bench_motion.py -o DIR`)\n"]
    text = "\n".join(md)
    (result / "bench_motion.md").write_text(text)
    write_csv(result / "bench_motion.csv", ["visibility", "motion"] + passes + ["total", "of_full", "cpu_frame_ms"],
              [[r["visibility"], r["motion"]] + [r.get(p, 0.0) for p in passes] + [r["total"], r["of_full"], r["cpu"]]
               for r in rows])
    print(text)


if __name__ == "__main__":
    sys.exit(main())
