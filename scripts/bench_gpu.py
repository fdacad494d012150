#!/usr/bin/env python3
"""The scaling benchmarks in one command, for a machine with a real GPU (or, with --quick, a smoke test anywhere).

    build/venv/bin/python scripts/bench_gpu.py -o DIR [--exe build/app/manylights] [--quick]

Runs, one after the other, with the renderer's default GL platform (EGL picks the GPU's device when there is one):

  * scripts/bench_gather.py  at 512x512 and 1024x1024, 1024 and 4096 VPLs, 5 rounds (brute force, culling,
                             hierarchical shading, both: time, speed-up, error against brute force);
  * scripts/bench_ssbc.py    at 512x512, 5 timed frames per configuration (SSBC's cost against the gather, the
                             hierarchical integrator at ssbc.scale 1, 2 and 4 against brute force);
  * scripts/bench_frame.py   at 512x512, 5 rounds: the whole default frame against the brute-force frame, both
                             against the stored Mitsuba reference;
  * scripts/bench_motion.py  at 512x512: the frame pass by pass when the camera, the light or an object moves
                             (render.incremental) against every pass every frame.

On a GPU the frames take milliseconds, so every configuration is repeated and medians are reported (on llvmpipe the
same command takes hours: use --quick there). DIR gets one folder per benchmark (each with its tables, CSVs and
capture records) and bench_gpu.md: the GL renderer, `nvidia-smi` when it is there, and every table, also printed.
Exit status: that of the first benchmark that fails (1 runtime failure, 2 bad input), else 0.
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from mltools import DEFAULT_EXE  # noqa: E402

FULL = [
    ("gather_512", "bench_gather.py", ["--size", "512x512", "--counts", "1024,4096", "--repeats", "5"]),
    ("gather_1024", "bench_gather.py", ["--size", "1024x1024", "--counts", "1024,4096", "--repeats", "5"]),
    ("ssbc_512", "bench_ssbc.py", ["--size", "512x512", "--frames", "5"]),
    ("frame_512", "bench_frame.py", ["--size", "512x512", "--repeats", "5"]),
    ("motion_512", "bench_motion.py", ["--size", "512x512"]),
]
QUICK = [
    ("gather_quick", "bench_gather.py", ["--quick"]),
    ("ssbc_quick", "bench_ssbc.py", ["--quick"]),
    ("frame_quick", "bench_frame.py", ["--quick"]),
    ("motion_quick", "bench_motion.py", ["--quick"]),
]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="the gather, SSBC, whole-frame and motion benchmarks in one run (for a real GPU)")
    ap.add_argument("-o", "--output", required=True, metavar="DIR")
    ap.add_argument("--exe", default=str(DEFAULT_EXE))
    ap.add_argument("--quick", action="store_true", help="the benchmarks' smoke tests (tiny images)")
    args = ap.parse_args(argv)
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    md = ["# Scaling benchmarks\n", "Made with `build/venv/bin/python scripts/bench_gpu.py " + " ".join(argv or sys.argv[1:])
          + "`.\n"]
    if shutil.which("nvidia-smi"):
        smi = subprocess.run(["nvidia-smi", "--query-gpu=name,driver_version,memory.total", "--format=csv,noheader"],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        md.append(f"- nvidia-smi: `{smi.stdout.strip()}`")
    for name, script, extra in QUICK if args.quick else FULL:
        t0 = time.monotonic()
        cmd = [sys.executable, str(HERE / script), "-o", str(out / name), "--exe", args.exe] + extra
        print("+ " + " ".join(cmd), file=sys.stderr, flush=True)
        rc = subprocess.run(cmd).returncode
        if rc != 0:
            print(f"bench_gpu: {script} failed with exit status {rc}", file=sys.stderr)
            return rc
        report = next((out / name).glob("bench_*.md"))
        md.append(f"\n## {name} ({time.monotonic() - t0:.0f} s)\n")
        md.append(report.read_text())
    (out / "bench_gpu.md").write_text("\n".join(md) + "\n")
    print(f"wrote {out / 'bench_gpu.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
