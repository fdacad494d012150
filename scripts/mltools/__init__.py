"""What the Python tools under scripts/ share (one copy of each):

    bootstrap  finds the venv: a script started with a python that lacks its packages re-executes itself with
               build/venv/bin/python (or $MANYLIGHTS_VENV/bin/python), or exits 2 saying in one line how to make it
    errors     BadInput (exit 2) and Failure (exit 1), the exit codes, and the guard that maps them
    sizes      parse_size: "WxH" -> (w, h)
    tables     fmt (numbers for tables), markdown_table, text_table, section, write_csv
    runner     run_exe (one run of the manylights executable, its exit status mapped to BadInput / Failure),
               run_capture (`manylights capture` on a generated script), capture_layer (a layer of a captured EXR),
               script_command (the command line that repeats a script's run)
    passes     pass_order: the passes of a scene in execution order, from `manylights passes --json`
    folders    replace_folder: build an output folder next to its place and rename it there at the end
    images     to_display, colours, save_png, strip, safe_name: the reports' small PNG images
    media      medium_mask (the medium's pixels, T_cam < 0.999), scan_row, errors (against a reference, whole image
               and medium's pixels), check_media_capture: what the media reports and benchmarks share

Every module imports only the standard library at import time (numpy and the like are imported inside the
functions that use them), so the bootstrap and the unit tests (tests/cli/test_mltools.py) run with any python3.
"""
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent.parent   # the repository
DEFAULT_EXE = ROOT / "build" / "app" / "manylights"
