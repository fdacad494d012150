"""What the benchmark and report scripts share: their errors and exit codes, running `manylights capture` on a
generated script, reading its EXRs, and writing tables.

Exit codes of every script: 0 success, 1 runtime failure (the renderer or a library failed), 2 bad input (named in
one line).
"""
from __future__ import annotations

import csv
import io
import json
import math
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import metrics  # noqa: E402


class BadInput(Exception):
    """Bad input: one line, exit status 2."""


class Failure(Exception):
    """Runtime failure: exit status 1."""


def run_guarded(run, args, argv, output_name: str) -> int:
    """Calls run(args, argv) -> output folder, mapping BadInput to exit 2 and Failure to exit 1."""
    try:
        out = run(args, argv)
    except BadInput as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except Failure as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    print(f"wrote {out / output_name}", file=sys.stderr)
    return 0


def parse_size(text: str):
    parts = text.lower().split("x")
    try:
        w, h = (int(p) for p in parts)
    except ValueError:
        raise BadInput(f"command line: --size: expected WxH (e.g. 256x256), got {text!r}")
    if not (1 <= w <= 16384 and 1 <= h <= 16384):
        raise BadInput(f"command line: --size: {text}: width and height must be in [1, 16384]")
    return w, h


def run_capture(exe: Path, script: dict, name: str, work: Path, keep: Path) -> tuple[dict, Path]:
    """Writes the capture script to work/<name>.json, runs `manylights capture` on it (niced); returns
    (capture.json, folder of the images). The script and the capture's records are copied to keep/."""
    cap_file = work / f"{name}.json"
    cap_file.write_text(json.dumps(script, indent=2) + "\n")
    out = work / name
    cmd = ["nice", "-n", "10", str(exe), "capture", str(cap_file), "-o", str(out)]
    if shutil.which("nice") is None:
        cmd = cmd[3:]
    print("+ " + " ".join(cmd), file=sys.stderr)
    t0 = time.monotonic()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode == 2:
        lines = [l for l in p.stderr.strip().splitlines() if l.strip()]
        msg = lines[-1] if lines else f"{cap_file}: rejected by manylights capture"
        raise BadInput(msg[len("error: "):] if msg.startswith("error: ") else msg)
    sys.stderr.write(p.stderr)
    if p.returncode != 0:
        raise Failure(f"manylights capture ({name}) failed with exit status {p.returncode}")
    print(f"  ({name}: {time.monotonic() - t0:.0f} s wall)", file=sys.stderr)
    try:
        summary = json.loads((out / "capture.json").read_text())
    except (OSError, ValueError) as e:
        raise Failure(f"{out / 'capture.json'}: {e}")
    kept = keep / name
    kept.mkdir(parents=True)
    shutil.copy(cap_file, keep / f"{name}.json")
    for f in ("capture.json", "timings.csv"):
        if (out / f).is_file():
            shutil.copy(out / f, kept / f)
    return summary, out


def layer(folder: Path, frame: dict, name: str) -> np.ndarray:
    """Layer `name` of a captured frame's EXR (capture.json frame entry), as float64."""
    f = folder / frame["files"]["exr"]
    try:
        return metrics.read_exr_layer(f, name).astype(np.float64)
    except (OSError, KeyError) as e:
        raise Failure(f"{f}: {e}")


def pass_names(rows, order) -> list:
    """The passes timed in rows, those in `order` first (in that order), then any others as they appear."""
    seen = [p for r in rows for p in r["passes"]]
    return [p for p in order if p in seen] + [p for p in dict.fromkeys(seen) if p not in order]


def fmt(v, digits=3, kind="f"):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    if kind == "e":
        return f"{v:.2e}"
    if kind == "%":
        return f"{v:+.{digits}f} %"
    return f"{v:.{digits}f}"


def write_csv(path: Path, header, rows):
    """One row per entry; None as an empty field, floats to 6 significant digits."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in rows:
        w.writerow(["" if v is None else (f"{v:.6g}" if isinstance(v, float) else v) for v in r])
    path.write_text(buf.getvalue())
