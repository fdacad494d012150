#!/usr/bin/env python3
"""Temporal stability of the VPLs under a moving light: coherent against random VPL patterns, in one run.

    build/venv/bin/python scripts/report_temporal.py -o DIR [--exe build/app/manylights] [--counts 256,1024,4096]
                                                      [--frames 12] [--size 128x128] [--reference-vpls 16384]
                                                      [--reference-bound inf] [--reference-temporal stable]
                                                      [--set KEY=VALUE] [--quick]

The spot of scenes/cornell_spot_circling.json circles the ceiling (4 s a turn); a capture sequence renders `--frames`
frames at 30 fps from t = 0 (3° of the circle a frame) for each VPL count and vpl_sample.temporal = coherent (the same
stratified pattern every frame: the VPLs slide with the light), stable (also a fixed share of each further bounce per
source VPL: none changes source) and random (a new pattern every frame: they jump). The
reference is our own frames with 16384 VPLs, unclamped (vpl_gather.bound = inf), stable (--reference-temporal: with
coherent the reference's own further-bounce VPLs hop between sources and its frame-to-frame change is noisy).

Per configuration:
  * temporal error: the mean over frame pairs of relMSE(ours(t+1) − ours(t), ref(t+1) − ref(t)) on `combined`
    (relMSE = mean((a − b)² / (b² + 0.01)) over RGB): how far our frame-to-frame change is from the true change;
  * flicker: the mean absolute frame-to-frame change of the `indirect` layer's luminance in the pixels whose reference
    indirect luminance changes by less than 1 % (the change visible without a reference), and the same over the mean
    indirect luminance there (relative flicker);
  * the mean per-frame relMSE of `combined` against the reference (the still-image error, for scale).
The goal: at 1024 VPLs coherent's temporal error at most 1/4 of random's. DIR gets report_temporal.md (also printed),
report_temporal.csv and captures/. Exit status: 0 success, 1 runtime failure, 2 bad input.
"""
from __future__ import annotations

import argparse
import shlex
import shutil
import sys
import tempfile
import time
from pathlib import Path

from mltools.bootstrap import require
require(__name__, "numpy", "OpenEXR")

import numpy as np  # noqa: E402

import metrics  # noqa: E402
from mltools import DEFAULT_EXE, ROOT  # noqa: E402
from mltools.errors import BadInput, guarded  # noqa: E402
from mltools.folders import replace_folder  # noqa: E402
from mltools.inputs import parse_settings  # noqa: E402
from mltools.runner import capture_layer, check_exe, run_capture  # noqa: E402
from mltools.sizes import parse_size  # noqa: E402
from mltools.tables import markdown_table, write_csv  # noqa: E402

SCENE = ROOT / "scenes" / "cornell_spot_circling.json"
FPS = 30.0
REFERENCE_VPLS = 16384
STABLE = 0.01  # a pixel whose reference changes by less than this fraction counts as still
MODES = ("coherent", "stable", "random")


def parse_counts(text: str) -> list[int]:
    try:
        counts = [int(c) for c in text.split(",") if c.strip()]
    except ValueError:
        raise BadInput(f"--counts: expected comma-separated integers, got {text!r}") from None
    if not counts or any(c < 1 or c > 65536 for c in counts):
        raise BadInput(f"--counts: each count must be in [1, 65536], got {text!r}")
    return counts


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="temporal stability: coherent vs random VPL patterns under a moving light")
    ap.add_argument("-o", "--out", required=True, type=Path)
    ap.add_argument("--exe", type=Path, default=DEFAULT_EXE)
    ap.add_argument("--counts", default="256,1024,4096", help="VPL counts (default 256,1024,4096)")
    ap.add_argument("--frames", type=int, default=12, help="frames of the sequence (default 12)")
    ap.add_argument("--size", default="128x128", help="WxH (default 128x128)")
    ap.add_argument("--reference-vpls", type=int, default=REFERENCE_VPLS, help="VPLs of the reference (default 16384)")
    ap.add_argument("--reference-bound", default="inf",
                    help="vpl_gather.bound of the reference (default inf: unclamped; a number: the flicker of the VPL "
                         "sampling alone, without the clamping's bias)")
    ap.add_argument("--reference-temporal", default="stable", choices=MODES,
                    help="vpl_sample.temporal of the reference (default stable: its further-bounce VPLs never change "
                         "source, so its own frame-to-frame change is steady; coherent is as steady since its shares)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a setting for our frames and the reference (repeatable)")
    ap.add_argument("--quick", action="store_true", help="24x24, 3 frames, few VPLs: checks that it runs")
    a = ap.parse_args(argv)
    a.argv = list(sys.argv[1:] if argv is None else argv)
    return guarded(run, a)


def run(a):
    extra = parse_settings(a.set)
    cfg = {"counts": parse_counts(a.counts), "frames": a.frames, "size": parse_size(a.size, "--size"),
           "reference": a.reference_vpls, "extra": extra, "reference_temporal": a.reference_temporal,
           "reference_bound": a.reference_bound if a.reference_bound == "inf" else float(a.reference_bound)}
    if a.quick:
        cfg.update(counts=[16, 64], frames=3, size=(24, 24), reference=256)
    if cfg["frames"] < 2:
        raise BadInput("--frames: at least 2 (the error is of frame-to-frame changes)")
    check_exe(a.exe)
    replace_folder(a.out, lambda result: build(a, cfg, result))


def sequence(a, cfg, name, settings, work, keep):
    script = {"version": 1, "scene": str(SCENE),
              "settings": {"render.size": list(cfg["size"]), "ssbc.iterations": 0, **cfg["extra"], **settings},
              "outputs": ["exr"], "layers": ["combined", "indirect"],
              "sequence": {"from": 0.0, "to": cfg["frames"] / FPS, "fps": FPS, "mp4": False}}
    summary, folder = run_capture(a.exe, script, name, work, keep)
    frames = summary["frames"]
    combined = [capture_layer(folder, f, "combined")[..., :3] for f in frames]
    indirect = [metrics.luminance(capture_layer(folder, f, "indirect")[..., :3]) for f in frames]
    shutil.rmtree(folder)
    return combined, indirect


def stability(ours, ref) -> dict:
    (oc, oi), (rc, ri) = ours, ref
    temporal, flicker, rel_flicker, still = [], [], [], []
    for t in range(len(oc) - 1):
        temporal.append(metrics.relmse(oc[t + 1] - oc[t], rc[t + 1] - rc[t]))
        change = np.abs(ri[t + 1] - ri[t])
        mask = change < STABLE * np.maximum(ri[t], 1e-12)
        if mask.any():
            d = np.abs(oi[t + 1] - oi[t])[mask]
            flicker.append(float(d.mean()))
            rel_flicker.append(float(d.mean() / max(float(ri[t][mask].mean()), 1e-12)))
    for t in range(len(oc)):
        still.append(metrics.relmse(oc[t], rc[t]))
    return {"temporal_error": float(np.mean(temporal)), "flicker": float(np.mean(flicker)) if flicker else float("nan"),
            "relative_flicker": float(np.mean(rel_flicker)) if rel_flicker else float("nan"),
            "still_relmse": float(np.mean(still))}


def build(a, cfg, result: Path):
    work = Path(tempfile.mkdtemp(prefix=".report_temporal_", dir=result.parent))
    keep = result / "captures"
    keep.mkdir(parents=True)
    t_start = time.monotonic()
    rows = []
    try:
        ref = sequence(a, cfg, f"reference_{cfg['reference']}",
                       {"vpl_sample.count": cfg["reference"], "vpl_gather.bound": cfg["reference_bound"],
                        "vpl_sample.temporal": cfg["reference_temporal"]},
                       work, keep)
        for n in cfg["counts"]:
            for mode in MODES:
                ours = sequence(a, cfg, f"{mode}_{n}", {"vpl_sample.count": n, "vpl_sample.temporal": mode}, work, keep)
                row = {"vpls": n, "temporal": mode, **stability(ours, ref)}
                rows.append(row)
                print(f"  {n} {mode}: temporal error {row['temporal_error']:.4g}, flicker {row['flicker']:.4g}",
                      file=sys.stderr)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    for r in rows:
        random = next(x for x in rows if x["vpls"] == r["vpls"] and x["temporal"] == "random")
        r["over_random"] = r["temporal_error"] / random["temporal_error"] if random["temporal_error"] > 0 else float("nan")
        r["flicker_over_random"] = r["flicker"] / random["flicker"] if random["flicker"] > 0 else float("nan")
    body = [[r["vpls"], r["temporal"], f"{r['temporal_error']:.4g}", f"{r['over_random']:.3f}", f"{r['flicker']:.4g}",
             f"{r['relative_flicker']:.4f}", f"{r['flicker_over_random']:.3f}", f"{r['still_relmse']:.4g}"] for r in rows]
    goals = [r for r in rows if r["vpls"] == 1024 and r["temporal"] != "random"]
    md = [f"# Temporal stability under a moving light ({cfg['size'][0]}x{cfg['size'][1]}, {cfg['frames']} frames at "
          f"{FPS:g} fps of scenes/cornell_spot_circling.json; reference: {cfg['reference']} VPLs, "
          f"{'unclamped' if cfg['reference_bound'] == 'inf' else 'b = ' + str(cfg['reference_bound'])}, "
          f"{cfg['reference_temporal']})\n",
          "temporal error: mean over frame pairs of relMSE(ours(t+1) − ours(t), ref(t+1) − ref(t)) on combined; "
          "× random: over the random pattern's at the same count. flicker: mean |Δ| of the indirect luminance from "
          "frame to frame where the reference's changes by < 1 % (relative: over the mean indirect luminance there). "
          "still relMSE: mean per-frame relMSE of combined against the reference.\n",
          markdown_table(["VPLs", "vpl_sample.temporal", "temporal error", "× random", "flicker", "relative flicker",
                          "flicker × random", "still relMSE"], body)]
    for goal in goals:
        md.append(f"\nGoal (1024 VPLs): {goal['temporal']} ≤ 1/4 of random — measured {goal['over_random']:.3f} "
                  f"({'met' if goal['over_random'] <= 0.25 else 'missed'}).\n")
    command = shlex.join(["build/venv/bin/python", "scripts/report_temporal.py", *(a.argv or ["-o", "DIR"])])
    md.append(f"\n({time.monotonic() - t_start:.0f} s; `{command}`)\n")
    text = "\n".join(md)
    (result / "report_temporal.md").write_text(text)
    write_csv(result / "report_temporal.csv",
              ["vpls", "temporal", "temporal_error", "over_random", "flicker", "relative_flicker", "flicker_over_random",
               "still_relmse"],
              [[r[k] for k in ("vpls", "temporal", "temporal_error", "over_random", "flicker", "relative_flicker",
                               "flicker_over_random", "still_relmse")] for r in rows])
    print(text)


if __name__ == "__main__":
    sys.exit(main())
