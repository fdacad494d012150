"""The one runner of the manylights executable: run_exe (any subcommand, exit status 2 -> BadInput with the
program's own one-line message, any other failure -> Failure) and on it run_capture (`manylights capture` on a
script this tool wrote) and capture_layer (a layer of a captured frame's EXR); script_command: the command line that
repeats a script's run."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from .errors import BadInput, Failure


def check_exe(exe) -> Path:
    """exe as a Path; BadInput when it is not an executable file."""
    exe = Path(exe)
    if not exe.is_file() or not os.access(exe, os.X_OK):
        raise BadInput(f"{exe}: manylights executable not found (--exe)")
    return exe


def last_error_line(stderr: str, default: str) -> str:
    """The program's one-line message: its last `error: ` line (without the prefix), else its last non-empty line."""
    lines = [line for line in stderr.strip().splitlines() if line.strip()]
    errors = [line for line in lines if line.startswith("error: ")]
    msg = errors[-1] if errors else lines[-1] if lines else default
    return msg[len("error: "):] if msg.startswith("error: ") else msg


def run_exe(exe, args, what: str, nice: bool = False, echo: bool = True, timeout=None,
            pass_stderr: bool = True) -> subprocess.CompletedProcess:
    """Runs `exe args...` (under `nice -n 10` when asked and there), stdout and stderr captured. Exit status 2 (bad
    input) raises BadInput with the program's message; another non-zero status, a timeout or an executable that does
    not start raise Failure naming `what`. stderr is passed on to ours unless pass_stderr is False."""
    cmd = [str(exe)] + [str(a) for a in args]
    if nice and shutil.which("nice") is not None:
        cmd = ["nice", "-n", "10"] + cmd
    if echo:
        print("+ " + " ".join(cmd), file=sys.stderr)
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise Failure(f"{what} did not finish within {timeout} s") from None
    except OSError as e:
        raise Failure(f"{what}: cannot run {exe}: {e}") from None
    if p.returncode == 2:
        raise BadInput(last_error_line(p.stderr, f"{what}: rejected as bad input"))
    if pass_stderr:
        sys.stderr.write(p.stderr)
    if p.returncode != 0:
        raise Failure(f"{what} failed with exit status {p.returncode}")
    return p


def capture(exe, script_file: Path, out: Path, what: str, nice: bool = False, extra=()) -> dict:
    """`manylights capture script_file -o out [extra...]` (extra: e.g. --set k=v); returns its capture.json."""
    run_exe(exe, ["capture", script_file, "-o", out] + list(extra), what, nice=nice)
    try:
        return json.loads((Path(out) / "capture.json").read_text())
    except (OSError, ValueError) as e:
        raise Failure(f"{Path(out) / 'capture.json'}: {e}") from None


def run_capture(exe: Path, script: dict, name: str, work: Path, keep: Path) -> tuple[dict, Path]:
    """Writes the capture script to work/<name>.json, runs `manylights capture` on it (niced); returns
    (capture.json, folder of the images). The script and the capture's records are copied to keep/."""
    cap_file = work / f"{name}.json"
    cap_file.write_text(json.dumps(script, indent=2) + "\n")
    out = work / name
    t0 = time.monotonic()
    summary = capture(exe, cap_file, out, f"manylights capture ({name})", nice=True)
    print(f"  ({name}: {time.monotonic() - t0:.0f} s wall)", file=sys.stderr)
    kept = keep / name
    kept.mkdir(parents=True)
    shutil.copy(cap_file, keep / f"{name}.json")
    for f in ("capture.json", "timings.csv"):
        if (out / f).is_file():
            shutil.copy(out / f, kept / f)
    return summary, out


def capture_layer(folder: Path, frame: dict, name: str):
    """Layer `name` of a captured frame's EXR (capture.json frame entry), as float64 (numpy)."""
    import numpy as np
    import metrics     # scripts/metrics.py (scripts/ is on the path of every script)
    f = folder / frame["files"]["exr"]
    try:
        return metrics.read_exr_layer(f, name).astype(np.float64)
    except (OSError, KeyError) as e:
        raise Failure(f"{f}: {e}") from None


def script_command(script: str, argv) -> str:
    """The command line that repeats a script's run from the repository root: `build/venv/bin/python
    scripts/<script> ARGS`, absolute paths inside the repository made relative to it."""
    from . import ROOT

    def rel(a):
        p = Path(a)
        if p.is_absolute():
            try:
                return str(p.relative_to(ROOT))
            except ValueError:
                return a
        return a
    return " ".join(["build/venv/bin/python", f"scripts/{script}"] + [rel(a) for a in argv])
