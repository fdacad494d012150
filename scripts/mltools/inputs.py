"""Reading the tools' JSON inputs (capture scripts, scenes, the reference index) with one-line BadInput errors."""
from __future__ import annotations

import json
from pathlib import Path

from .errors import BadInput


def load_json(path: Path, what: str):
    """The parsed JSON of path; BadInput naming the file when it is missing or not JSON."""
    if not path.is_file():
        raise BadInput(f"{path}: {what} not found")
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as e:
        raise BadInput(f"{path}: not valid JSON: {e}")


def parse_settings(pairs, option: str = "--set") -> dict:
    """KEY=VALUE strings (a repeatable command-line option) as a settings dict: each value parsed as JSON (numbers,
    true/false, lists), else kept as the string. BadInput names the option for an entry without '='."""
    out = {}
    for kv in pairs or []:
        if "=" not in kv:
            raise BadInput(f"command line: {option} {kv!r}: expected KEY=VALUE")
        k, v = kv.split("=", 1)
        try:
            out[k] = json.loads(v)
        except ValueError:
            out[k] = v
    return out


def int_option(cfg: dict, key: str, value, option: str, lo: int, hi: int) -> None:
    """A command-line integer option that overrides cfg[key] when given (value not None); BadInput naming the option
    when it lies outside [lo, hi]."""
    if value is None:
        return
    if not lo <= value <= hi:
        raise BadInput(f"command line: {option}: {value}: must be in [{lo}, {hi}]")
    cfg[key] = value
