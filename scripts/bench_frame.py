#!/usr/bin/env python3
"""The whole default frame: its time and its error against the stored Mitsuba reference, against the frame of the
brute-force paths it replaced, measured in one run.

    build/venv/bin/python scripts/bench_frame.py -o DIR [--exe build/app/manylights] [--size 512x512]
                                                 [--count 1024] [--bounces 4] [--repeats N] [--seeds 1,2]
                                                 [--configs NAME,NAME,...] [--set KEY=VALUE ...] [--quick]
                                                 [--keep-exr]

On scenes/cornell_spot.json (its own settings otherwise: exact visibility, bound b = 4, interleave 1) one
`manylights capture` per VPL seed renders the same VPLs in these configurations, over and over in turn
(`--repeats` rounds; a round is one frame of each):

  * brute          vpl_gather.cull false, vpl_gather.hierarchical false, ssbc.iterations 0: the default frame when
                   issue 15 was filed (every VPL at every pixel) — the baseline
  * cull           exact per-tile culling only (the default of the stops before hierarchical shading was)
  * default        the program's defaults (nothing set; whatever `manylights` ships today)
  * hier+cull      vpl_gather.hierarchical true, vpl_gather.cull true
  * hier+ssbc2     hier+cull with ssbc.iterations 2 (hierarchical integrator)
  * hier+ssbc2_s2  the same at ssbc.scale 2 (one SSBC receiver per 2×2 pixels)

--configs picks some of them (brute, the baseline, is always rendered).

Reported per configuration: the median over rounds (and seeds) of the frame's GPU time (the sum of its passes' timer
queries) and of `vpl_gather` and `ssbc`; the frame's speed-up over brute force (ratio of the medians, and the median
of the per-round ratios: a round renders them one after the other, so its ratio sees the least drift of the
machine's load); and the `combined` layer against the stored Mitsuba reference `tests/reference/cornell_spot.full.exr`
(all bounces): the frame is box-filtered down to the reference's size (k × k pixel means, k = size / reference size:
the same box filter Mitsuba's reference uses), then relMSE (mean (t − r)² / (r² + 0.01), scripts/metrics.py), energy
ratio, both over the whole image and over the concave-corner mask of scripts/report.py (computed from a frame rendered
at the reference's size), and HDR-FLIP; and the relMSE against brute force's own full-size frame (what the faster
paths add). Errors are means over the seeds.

The issue's goal (#15): the whole default frame at 512² (1024 VPLs, 4 bounces) ≥ 3× faster than the brute-force
frame at equal or lower error against the Mitsuba reference. The summary table checks it for `default` and for each
configuration.

Times are GL timer-query values. On llvmpipe absolute times say nothing about a GPU and move with the machine's load:
read the ratios. A capture first renders one priming frame per configuration (64 VPLs) so every timed frame runs on
compiled shaders and allocated targets.

DIR gets bench_frame.md (the tables, also printed), frame.csv and captures/ (the capture scripts, capture.json and
timings.csv; the EXRs only with --keep-exr). Everything is written to a temporary folder next to DIR and renamed at the
end, so a failure leaves DIR as it was. --quick renders 128x128 with 64 VPLs, 2 bounces and one round (the ctest
`cli.BenchFrameQuick`): it checks that the benchmark runs; its numbers mean little.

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

import metrics  # noqa: E402
from mltools import DEFAULT_EXE, ROOT  # noqa: E402
from mltools.errors import BadInput, Failure, run_guarded  # noqa: E402
from mltools.folders import replace_folder  # noqa: E402
from mltools.inputs import int_option, load_json, parse_settings  # noqa: E402
from mltools.runner import capture_layer as layer, check_exe, run_capture, script_command  # noqa: E402
from mltools.sizes import parse_size  # noqa: E402
from mltools.tables import fmt, section, write_csv  # noqa: E402

SCENE = ROOT / "scenes" / "cornell_spot.json"
REFERENCES = ROOT / "tests" / "reference"
BASELINE = "brute"
HIER = {"vpl_gather.hierarchical": True, "vpl_gather.cull": True, "ssbc.iterations": 0}
CONFIGS = {
    "brute": {"vpl_gather.cull": False, "vpl_gather.hierarchical": False, "ssbc.iterations": 0},
    "cull": {"vpl_gather.cull": True, "vpl_gather.hierarchical": False, "ssbc.iterations": 0},
    "default": {},
    "hier+cull": HIER,
    "hier+ssbc2": dict(HIER, **{"ssbc.iterations": 2, "ssbc.integrator": "hierarchical", "ssbc.scale": 1}),
    "hier+ssbc2_s2": dict(HIER, **{"ssbc.iterations": 2, "ssbc.integrator": "hierarchical", "ssbc.scale": 2}),
}
GOAL_SPEEDUP = 3.0

FULL = {"size": (512, 512), "count": 1024, "bounces": 4, "repeats": 1, "seeds": [1], "prime_count": 64}
QUICK = {"size": (128, 128), "count": 64, "bounces": 2, "repeats": 1, "seeds": [1], "prime_count": 16}


def frame_name(name: str, r: int) -> str:
    return f"{name.replace('+', '_')}_r{r}"


def capture_script(cfg, seed: int, extra: dict):
    frames = [{"name": f"prime_{name.replace('+', '_')}",
               "settings": dict(settings, **{"vpl_sample.count": cfg["prime_count"]})}
              for name, settings in cfg["configs"].items()]
    for r in range(cfg["repeats"]):
        for name, settings in cfg["configs"].items():
            frames.append({"name": frame_name(name, r), "settings": dict(settings)})
    settings = {"render.size": list(cfg["size"]), "output.exr_pixel_type": "float",
                "vpl_sample.count": cfg["count"], "vpl_sample.bounces": cfg["bounces"], "vpl_sample.seed": seed}
    settings.update(extra)
    return {"version": 1, "scene": str(SCENE), "settings": settings, "outputs": ["exr"],
            "layers": ["combined"], "timing": {"warmup": 0, "frames": 1}, "frames": frames}


def mask_script(size):
    """One cheap frame at the reference's size for the corner mask (normals and depth; no VPLs needed)."""
    return {"version": 1, "scene": str(SCENE), "settings": {"render.size": list(size), "output.exr_pixel_type": "float",
                                                           "vpl_gather.enabled": False, "ssbc.iterations": 0},
            "outputs": ["exr"], "layers": ["normal", "depth"], "timing": {"warmup": 0, "frames": 1},
            "frames": [{"name": "mask"}]}


def reference_size():
    info = load_json(REFERENCES / "references.json", "reference index").get("cornell_spot")
    if not isinstance(info, dict) or "size" not in info:
        raise BadInput(f"{REFERENCES / 'references.json'}: cornell_spot: no `size`")
    return parse_size(info["size"], "references.json cornell_spot.size")


def measure(cfg, summary, folder, ref, corners, k):
    frames = {fr["frame"]: fr for fr in summary["frames"]}
    brute_full = layer(folder, frames[frame_name(BASELINE, 0)], "combined")[..., :3]
    rows = {}
    for name in cfg["configs"]:
        times = []
        for r in range(cfg["repeats"]):
            fr = frames[frame_name(name, r)]
            base = frames[frame_name(BASELINE, r)]
            g = fr["gpu_ms"]
            times.append((fr["gpu_total_ms"], g.get("vpl_gather", float("nan")), g.get("ssbc", 0.0),
                          base["gpu_total_ms"] / fr["gpu_total_ms"], g))
        fr = frames[frame_name(name, 0)]
        img = layer(folder, fr, "combined")[..., :3]
        if not np.isfinite(img).all():
            raise Failure(f"{folder / fr['files']['exr']}: non-finite values in `combined`")
        small = metrics.block_mean(img, k)
        rows[name] = {"times": times,
                      "relmse": metrics.relmse(small, ref), "energy": metrics.energy_ratio(small, ref),
                      "corner_relmse": metrics.relmse(small, ref, corners),
                      "corner_energy": metrics.energy_ratio(small, ref, corners),
                      "flip_hdr": metrics.flip_mean(small, ref, hdr=True),
                      "added": metrics.relmse(img, brute_full)}
    return rows


def combine(cfg, per_seed):
    """Medians of the times over rounds and seeds, means of the errors over seeds."""
    out = []
    for name in cfg["configs"]:
        t = [x for rows in per_seed for x in rows[name]["times"]]
        tb = [x for rows in per_seed for x in rows[BASELINE]["times"]]
        frame = float(np.median([x[0] for x in t]))
        row = {"name": name, "frame_ms": frame, "gather_ms": float(np.median([x[1] for x in t])),
               "ssbc_ms": float(np.median([x[2] for x in t])),
               "speedup": float(np.median([x[0] for x in tb])) / frame,
               "speedup_rounds": float(np.median([x[3] for x in t])),
               "passes": {p: float(np.median([x[4].get(p, 0.0) for x in t])) for p in t[0][4]},
               "settings": cfg["configs"][name]}
        for key in ("relmse", "energy", "corner_relmse", "corner_energy", "flip_hdr", "added"):
            row[key] = float(np.mean([rows[name][key] for rows in per_seed]))
        out.append(row)
    return out


def tables(cfg, rows, corners_n, ref_size):
    md = []
    size = cfg["size"]
    base = next(r for r in rows if r["name"] == BASELINE)
    md += section(f"The whole frame: cornell_spot {size[0]}×{size[1]}, {cfg['count']} VPLs, {cfg['bounces']} bounces, "
                  f"seeds {','.join(map(str, cfg['seeds']))}, {cfg['repeats']} round(s)",
                  ["config", "frame ms", "vpl_gather ms", "ssbc ms", "speed-up (medians / per round)",
                   "relMSE vs Mitsuba", "energy", "corner relMSE", "corner energy", "HDR-FLIP", "added relMSE vs brute"],
                  [[r["name"], fmt(r["frame_ms"], 0), fmt(r["gather_ms"], 0), fmt(r["ssbc_ms"], 0),
                    f"{r['speedup']:.2f} / {r['speedup_rounds']:.2f}", fmt(r["relmse"], kind="e"), fmt(r["energy"], 4),
                    fmt(r["corner_relmse"], kind="e"), fmt(r["corner_energy"], 4), fmt(r["flip_hdr"], 4),
                    fmt(r["added"], kind="e")] for r in rows],
                  f"GPU ms: medians over rounds and seeds of the sum of the passes' timer queries. Errors: `combined` "
                  f"box-filtered to {ref_size[0]}×{ref_size[1]} against tests/reference/cornell_spot.full.exr (Mitsuba, "
                  f"all bounces); corners: the {corners_n} pixels of report.py's concave-corner mask; means over the "
                  "seeds. `added`: relMSE of the full-size `combined` against brute force's (same VPLs).")
    passes = sorted({p for r in rows for p in r["passes"]})
    md += section("Per-pass GPU time (ms, medians)", ["config"] + passes,
                  [[r["name"]] + [fmt(r["passes"].get(p, 0.0), 0) for p in passes] for r in rows])
    goal = []
    for r in rows:
        if r["name"] == BASELINE:
            continue
        fast = min(r["speedup"], r["speedup_rounds"]) >= GOAL_SPEEDUP
        accurate = r["relmse"] <= base["relmse"]
        goal.append([r["name"], f"{r['speedup']:.2f} / {r['speedup_rounds']:.2f}", fmt(r["relmse"], kind="e"),
                     fmt(base["relmse"], kind="e"), "yes" if fast and accurate else
                     "no (" + ", ".join(w for w, ok in (("speed", fast), ("error", accurate)) if not ok) + ")"])
    md += section("The issue's goal: ≥ 3× faster than the brute-force frame at equal or lower error against Mitsuba",
                  ["config", "speed-up (medians / per round)", "relMSE vs Mitsuba", "brute's", "goal met"], goal,
                  "Both speed-up figures must reach 3; `default` is what the program ships.")
    return md


def run(args, argv):
    cfg = dict(QUICK if args.quick else FULL)
    if args.size:
        cfg["size"] = parse_size(args.size)
    int_option(cfg, "count", args.count, "--count", 1, 16384)
    int_option(cfg, "bounces", args.bounces, "--bounces", 1, 8)
    int_option(cfg, "repeats", args.repeats, "--repeats", 1, 20)
    if args.seeds:
        try:
            cfg["seeds"] = [int(s) for s in args.seeds.split(",")]
        except ValueError:
            raise BadInput(f"command line: --seeds: {args.seeds!r}: expected integers separated by commas") from None
        if not cfg["seeds"] or any(s < 0 for s in cfg["seeds"]):
            raise BadInput(f"command line: --seeds: {args.seeds!r}: expected non-negative integers")
    ref_size = reference_size()
    if cfg["size"][0] % ref_size[0] or cfg["size"][1] % ref_size[1] or \
            cfg["size"][0] // ref_size[0] != cfg["size"][1] // ref_size[1]:
        raise BadInput(f"command line: --size: {cfg['size'][0]}x{cfg['size'][1]}: must be the same multiple of the "
                       f"reference's {ref_size[0]}x{ref_size[1]} in both directions")
    cfg["configs"] = dict(CONFIGS)
    if args.configs:
        names = [n.strip() for n in args.configs.split(",") if n.strip()]
        unknown = [n for n in names if n not in CONFIGS]
        if unknown or not names:
            raise BadInput(f"command line: --configs: {', '.join(unknown) or repr(args.configs)}: expected names "
                           f"from {', '.join(CONFIGS)}")
        cfg["configs"] = {n: CONFIGS[n] for n in CONFIGS if n == BASELINE or n in names}
    cfg["extra"] = parse_settings(args.set)
    exe = check_exe(args.exe)
    for f in (SCENE, REFERENCES / "cornell_spot.full.exr"):
        if not f.is_file():
            raise BadInput(f"{f}: not found")
    return replace_folder(args.output, lambda tmp: build(args, argv, cfg, exe, ref_size, tmp))


def build(args, argv, cfg, exe: Path, ref_size, tmp: Path):
    import report   # scripts/report.py: the corner mask the reports use
    keep = tmp / "captures"
    keep.mkdir()
    work = Path(tempfile.mkdtemp(prefix="bench_frame-"))
    t0 = time.monotonic()
    k = cfg["size"][0] // ref_size[0]
    ref = metrics.read_exr_layer(REFERENCES / "cornell_spot.full.exr", "full").astype(np.float64)[..., :3]
    if ref.shape[:2] != (ref_size[1], ref_size[0]):
        raise Failure(f"{REFERENCES / 'cornell_spot.full.exr'}: {ref.shape[1]}x{ref.shape[0]}, references.json says "
                      f"{ref_size[0]}x{ref_size[1]}")
    per_seed, gl = [], {}
    try:
        summary, folder = run_capture(exe, mask_script(ref_size), "bench_frame_mask", work, keep)
        fr = summary["frames"][0]
        camera = load_json(SCENE, "scene")["camera"]
        depth = layer(folder, fr, "depth")
        corners = report.corner_mask(layer(folder, fr, "normal")[..., :3], depth[..., 0] if depth.ndim == 3 else depth,
                                     camera)
        shutil.rmtree(folder, ignore_errors=True)
        for seed in cfg["seeds"]:
            name = f"bench_frame_seed{seed}"
            summary, folder = run_capture(exe, capture_script(cfg, seed, cfg["extra"]), name, work, keep)
            per_seed.append(measure(cfg, summary, folder, ref, corners, k))
            gl = gl or summary.get("gl", {})
            if args.keep_exr:
                for f in folder.glob("*.exr"):
                    shutil.copy(f, keep / name / f.name)
            shutil.rmtree(folder, ignore_errors=True)
    except (KeyError, ValueError, ZeroDivisionError, StopIteration, IndexError) as e:
        raise Failure(f"unexpected capture output: {e!r}")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    wall = time.monotonic() - t0
    rows = combine(cfg, per_seed)
    write_csv(tmp / "frame.csv",
              ["config", "settings", "frame_ms", "vpl_gather_ms", "ssbc_ms", "speedup_medians", "speedup_rounds",
               "relmse_vs_mitsuba", "energy_vs_mitsuba", "corner_relmse", "corner_energy", "flip_hdr",
               "added_relmse_vs_brute"],
              [[r["name"], json.dumps(r["settings"], sort_keys=True), r["frame_ms"], r["gather_ms"], r["ssbc_ms"],
                r["speedup"], r["speedup_rounds"], r["relmse"], r["energy"], r["corner_relmse"], r["corner_energy"],
                r["flip_hdr"], r["added"]] for r in rows])
    md = tables(cfg, rows, int(corners.sum()), ref_size)
    head = ["# The whole frame: time and error against Mitsuba\n",
            "Made with one command, from the repository root:\n",
            "```sh\n" + script_command("bench_frame.py", argv) + "\n```\n",
            f"- GL renderer `{gl.get('renderer', '?')}` (platform `{gl.get('platform', '?')}`), {os.cpu_count()} "
            f"CPU cores, {wall:.0f} s of wall time" + (" (**--quick**: a smoke test, the numbers mean little)"
                                                         if args.quick else "") + ".",
            "- On llvmpipe absolute times say nothing about a GPU: read the ratios. How to read the tables: "
            "README.md, *Benchmark: the whole frame*.\n"]
    (tmp / "bench_frame.md").write_text("\n".join(head + md))
    print("\n".join(md))


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description="the whole default frame against the brute-force frame: GPU time and "
                                             "error against the Mitsuba reference (cornell_spot)")
    ap.add_argument("-o", "--output", required=True, metavar="DIR")
    ap.add_argument("--exe", default=str(DEFAULT_EXE))
    ap.add_argument("--size", metavar="WxH", help="image size, a multiple of the reference's (default 512x512)")
    ap.add_argument("--count", type=int, metavar="N", help="vpl_sample.count (default 1024)")
    ap.add_argument("--bounces", type=int, metavar="N", help="vpl_sample.bounces (default 4)")
    ap.add_argument("--repeats", type=int, metavar="N", help="rounds of every configuration (default 1)")
    ap.add_argument("--seeds", metavar="S,S,...", help="vpl_sample.seed values, one capture each (default 1)")
    ap.add_argument("--configs", metavar="NAME,...", help="only these configurations (and brute, the baseline)")
    ap.add_argument("--set", action="append", metavar="KEY=VALUE", help="a setting for every frame (repeatable)")
    ap.add_argument("--quick", action="store_true", help="128x128, 64 VPLs, 2 bounces, one round (smoke test)")
    ap.add_argument("--keep-exr", action="store_true", help="keep the EXRs in DIR/captures/<capture>/")
    args = ap.parse_args(argv)
    return run_guarded(run, args, argv, "bench_frame.md")


if __name__ == "__main__":
    sys.exit(main())
