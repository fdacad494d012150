#!/usr/bin/env python3
"""The Python tooling package scripts/mltools: the size parser, the table formatter and CSV writer, the exit codes,
the pass order read from `manylights passes --json` (against a JSON literal and a stand-in executable: the real
subcommand is not needed), and the venv bootstrap of every script (started with a python without numpy and no venv:
exit 2, one line on stderr; with a venv: re-executed in it with its arguments).

Run by ctest (tests/cli.cmake) as:
    test_mltools.py                  (cli.Mltools: standard library only, no venv, no renderer)
    test_mltools.py ScriptsHelp      (cli.ScriptsHelp: every scripts/NAME.py --help, started with `python -S` so
                                      that it must find the venv itself: $MANYLIGHTS_VENV, else build/venv)
"""
import argparse
import contextlib
import io
import json
import math
import os
import stat
import subprocess
import sys
import tempfile
import textwrap
import unittest
from pathlib import Path

SRC = Path(__file__).resolve().parents[2]
SCRIPTS = SRC / "scripts"
sys.path.insert(0, str(SCRIPTS))

from mltools import bootstrap, errors, passes, sizes, tables  # noqa: E402

# Every script a user starts (scripts/NAME.py); each needs numpy at least.
SCRIPT_NAMES = sorted(p.name for p in SCRIPTS.glob("*.py"))

# A pass graph of the shape `manylights passes SCENE.json --json` prints (a scene with a spot light, VPLs on).
PASS_GRAPH = {
    "scene": "scenes/cornell_spot.json",
    "passes": [
        {"name": "gbuffer", "inputs": [],
         "outputs": [{"name": "gbuffer.position", "kind": "texture2d", "format": "rgba32f", "size": "screen",
                      "layer": None, "view": None},
                     {"name": "gbuffer.albedo", "kind": "texture2d", "format": "rgba8", "size": "screen",
                      "layer": {"name": "albedo", "channels": ["R", "G", "B"], "meaning": "diffuse albedo"},
                      "view": "albedo"}],
         "settings": []},
        {"name": "light_shadow", "inputs": [],
         "outputs": [{"name": "light_shadow.distance", "kind": "texture2d_array", "format": "r32f",
                      "size": "light_shadow.resolution", "layer": None, "view": None}],
         "settings": ["light_shadow.resolution"]},
        {"name": "direct",
         "inputs": [{"name": "gbuffer.position", "kind": "texture2d", "optional": False},
                    {"name": "light_shadow.distance", "kind": "texture2d_array", "optional": False}],
         "outputs": [{"name": "direct.radiance", "kind": "texture2d", "format": "rgba16f", "size": "screen",
                      "layer": {"name": "direct", "channels": ["R", "G", "B"], "meaning": "direct light"},
                      "view": "direct"}],
         "settings": ["direct.pcf_radius", "direct.shadow_bias"]},
        {"name": "vpl_sample", "inputs": [{"name": "rsm.flux", "kind": "texture2d_array", "optional": False}],
         "outputs": [{"name": "vpl_sample.vpls", "kind": "buffer", "format": None, "size": "vpl_sample.count",
                      "layer": None, "view": None}],
         "settings": ["vpl_sample.count", "vpl_sample.bounces"]},
        {"name": "vpl_gather", "inputs": [{"name": "vpl_sample.vpls", "kind": "buffer", "optional": False},
                                          {"name": "shadow_exact.atlas", "kind": "texture2d", "optional": True}],
         "outputs": [{"name": "vpl_gather.indirect", "kind": "texture2d", "format": "rgba16f", "size": "screen",
                      "layer": {"name": "indirect", "channels": ["R", "G", "B"], "meaning": "indirect light"},
                      "view": "indirect"}],
         "settings": ["vpl_gather.bound", "vpl_gather.interleave"]},
        {"name": "composite", "inputs": [{"name": "direct.radiance", "kind": "texture2d", "optional": False}],
         "outputs": [{"name": "composite.combined", "kind": "texture2d", "format": "rgba32f", "size": "screen",
                      "layer": {"name": "combined", "channels": ["R", "G", "B", "A"], "meaning": "all light"},
                      "view": "combined"}],
         "settings": []},
        {"name": "tonemap", "inputs": [{"name": "composite.combined", "kind": "texture2d", "optional": False}],
         "outputs": [], "settings": ["tonemap.view", "tonemap.exposure"]},
    ],
    "layers": [{"name": "combined", "pass": "composite", "resource": "composite.combined",
                "channels": ["R", "G", "B", "A"], "meaning": "all light"}],
    "views": ["combined", "direct", "indirect", "albedo"],
}
ORDER = ["gbuffer", "light_shadow", "direct", "vpl_sample", "vpl_gather", "composite", "tonemap"]


def write_exe(folder: Path, name: str, text: str) -> Path:
    p = folder / name
    p.write_text(text)
    p.chmod(p.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
    return p


def fake_manylights(folder: Path, stdout: str, status: int = 0, stderr: str = "") -> Path:
    """An executable that records its arguments in folder/args.json and prints stdout / stderr with exit status."""
    folder.mkdir(parents=True, exist_ok=True)
    return write_exe(folder, "manylights", textwrap.dedent(f"""\
        #!{sys.executable}
        import json, sys
        json.dump(sys.argv[1:], open({str(folder / "args.json")!r}, "w"))
        sys.stdout.write({stdout!r})
        sys.stderr.write({stderr!r})
        sys.exit({status})
        """))


class ParseSize(unittest.TestCase):
    def test_valid(self):
        for text, size in (("256x256", (256, 256)), ("64X32", (64, 32)), ("1x16384", (1, 16384)),
                           ("16384x1", (16384, 1))):
            with self.subTest(text=text):
                self.assertEqual(sizes.parse_size(text), size)

    def test_invalid(self):
        for text in ("256", "axb", "0x5", "5x0", "16385x1", "1x2x3", "-1x5", "", "x", "2.5x3"):
            with self.subTest(text=text):
                with self.assertRaises(errors.BadInput) as cm:
                    sizes.parse_size(text)
                self.assertTrue(str(cm.exception).startswith("command line: --size: "), str(cm.exception))
                self.assertNotIn("\n", str(cm.exception))

    def test_message_names_the_option(self):
        with self.assertRaises(errors.BadInput) as cm:
            sizes.parse_size("big", option="--image")
        self.assertEqual(str(cm.exception), "command line: --image: expected WxH (e.g. 256x256), got 'big'")
        with self.assertRaises(errors.BadInput) as cm:
            sizes.parse_size("0x4")
        self.assertEqual(str(cm.exception), "command line: --size: 0x4: width and height must be in [1, 16384]")

    def test_argparse_type(self):
        ap = argparse.ArgumentParser(prog="x")
        ap.add_argument("--size", type=sizes.size_arg)
        self.assertEqual(ap.parse_args(["--size", "8x4"]).size, (8, 4))
        err = io.StringIO()
        with contextlib.redirect_stderr(err), self.assertRaises(SystemExit) as cm:
            ap.parse_args(["--size", "8"])
        self.assertEqual(cm.exception.code, 2)
        self.assertIn("argument --size: expected WxH (e.g. 256x256), got '8'", err.getvalue())


class Tables(unittest.TestCase):
    def test_fmt(self):
        f = tables.fmt
        self.assertEqual(f(None), "–")
        self.assertEqual(f(float("nan"), 2, "e"), "–")
        self.assertEqual(f(1.23456), "1.235")
        self.assertEqual(f(1.23456, 1), "1.2")
        self.assertEqual(f(12, 0), "12")
        self.assertEqual(f(0.000123456, kind="e"), "1.23e-04")
        self.assertEqual(f(5.0, 1, "%"), "+5.0 %")
        self.assertEqual(f(-15.62, 1, "%"), "-15.6 %")
        self.assertEqual(f(0.000416, 3, "g"), "0.000416")
        self.assertEqual(f(6.8647, 4, "g"), "6.865")
        self.assertEqual(f(64, 3, "g"), "64")
        self.assertEqual(f("ism_p1024", 3, "g"), "ism_p1024")
        self.assertEqual(f(math.inf), "inf")

    def test_markdown_table(self):
        self.assertEqual(tables.markdown_table(["a", "b c"], [[1, "x"], [2.5, None]]),
                         "| a | b c |\n|---|---|\n| 1 | x |\n| 2.5 | None |")
        self.assertEqual(tables.markdown_table(["a"], []), "| a |\n|---|")

    def test_text_table(self):
        self.assertEqual(tables.text_table(["name", "ms"], [["gbuffer", "1.25"], ["ssbc", "12.50"]]),
                         "name     ms   \n-------  -----\ngbuffer  1.25 \nssbc     12.50")

    def test_section(self):
        self.assertEqual(tables.section("T", ["a"], [[1]], "note"), ["### T\n", "note\n", "| a |\n|---|\n| 1 |", ""])
        self.assertEqual(tables.section("T", ["a"], [[1]]), ["### T\n", "| a |\n|---|\n| 1 |", ""])

    def test_csv(self):
        rows = [["x", 1, 0.1234567891, None, True], ["y,z", 2, float("nan"), 1e-9, False]]
        self.assertEqual(tables.csv_text(["s", "i", "f", "n", "b"], rows),
                         's,i,f,n,b\nx,1,0.123457,,True\n"y,z",2,nan,1e-09,False\n')
        self.assertEqual(tables.csv_text(["f", "g"], [[0.1234567891, None]], float_format=None), "f,g\n0.1234567891,\n")
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "t.csv"
            tables.write_csv(path, ["a"], [[1.5]])
            self.assertEqual(path.read_bytes(), b"a\n1.5\n")


class Errors(unittest.TestCase):
    def test_exit_codes(self):
        def bad():
            raise errors.BadInput("scene.json: /camera: expected an object")

        def failed():
            raise errors.Failure("manylights capture failed with exit status 1")

        for fn, code, line in ((bad, 2, "error: scene.json: /camera: expected an object\n"),
                               (failed, 1, "error: manylights capture failed with exit status 1\n"),
                               (lambda: None, 0, ""), (lambda: 3, 3, "")):
            err = io.StringIO()
            with contextlib.redirect_stderr(err):
                self.assertEqual(errors.guarded(fn), code)
            self.assertEqual(err.getvalue(), line)

    def test_run_guarded_says_where(self):
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            self.assertEqual(errors.run_guarded(lambda args, argv: Path("/tmp/out"), None, [], "report.md"), 0)
        self.assertEqual(err.getvalue(), "wrote /tmp/out/report.md\n")


class PassOrder(unittest.TestCase):
    def test_parse_literal(self):
        graph = passes.parse_pass_graph(json.dumps(PASS_GRAPH))
        self.assertEqual(passes.pass_names_of(graph), ORDER)
        self.assertEqual(graph["views"], ["combined", "direct", "indirect", "albedo"])

    def test_parse_minimal(self):
        self.assertEqual(passes.pass_names_of(passes.parse_pass_graph('{"passes": [{"name": "a"}, {"name": "b"}]}')),
                         ["a", "b"])

    def test_parse_errors(self):
        cases = {
            "not json": "not JSON",
            "[]": "/: expected an object",
            "{}": "/passes: expected a list",
            '{"passes": [1]}': "/passes/0: expected an object",
            '{"passes": [{"inputs": []}]}': "/passes/0/name: expected a pass name",
            '{"passes": [{"name": "a"}, {"name": "a"}]}': "/passes/1/name: pass 'a' listed twice",
            '{"passes": [{"name": "a", "outputs": {}}]}': "/passes/0/outputs: expected a list",
            '{"passes": [{"name": "a", "inputs": [{"kind": "buffer"}]}]}': "/passes/0/inputs/0",
            '{"passes": [], "views": "combined"}': "/views: expected a list",
        }
        for text, fragment in cases.items():
            with self.subTest(text=text):
                with self.assertRaises(passes.PassOrderError) as cm:
                    passes.parse_pass_graph(text, "SRC")
                self.assertIn(fragment, str(cm.exception))
                self.assertTrue(str(cm.exception).startswith("SRC: "))
                self.assertIsInstance(cm.exception, errors.Failure)

    def test_setting_text(self):
        t = passes.setting_text
        self.assertEqual(t("render.size", [256, 128]), "256x128")
        self.assertEqual(t("render.size", (32, 32)), "32x32")
        self.assertEqual(t("vpl_gather.enabled", True), "true")
        self.assertEqual(t("ism.pull_push", False), "false")
        self.assertEqual(t("vpl_gather.bound", "inf"), "inf")
        self.assertEqual(t("vpl_gather.bound", math.inf), "inf")
        self.assertEqual(t("vpl_gather.bound", 0.25), "0.25")
        self.assertEqual(t("vpl_sample.count", 4096), "4096")
        self.assertEqual(t("ssbc.integrator", "hierarchical"), "hierarchical")
        for bad in ([1, 2, 3], [1.5, 2], {"a": 1}, float("nan"), None):
            with self.subTest(value=bad), self.assertRaises(passes.PassOrderError):
                t("k.k", bad)

    def test_runs_the_subcommand(self):
        with tempfile.TemporaryDirectory() as tmp:
            exe = fake_manylights(Path(tmp), json.dumps(PASS_GRAPH))
            order = passes.pass_order(exe, "scenes/cornell_spot.json",
                                      {"render.size": [32, 32], "vpl_gather.enabled": True, "vpl_gather.bound": 4,
                                       "ssbc.iterations": 1, "vpl_gather.visibility": "exact"})
            self.assertEqual(order, ORDER)
            self.assertEqual(json.loads((Path(tmp) / "args.json").read_text()),
                             ["passes", "scenes/cornell_spot.json", "--set", "render.size=32x32",
                              "--set", "vpl_gather.enabled=true", "--set", "vpl_gather.bound=4",
                              "--set", "ssbc.iterations=1", "--set", "vpl_gather.visibility=exact", "--json"])
            passes.pass_order(exe, "s.json")
            self.assertEqual(json.loads((Path(tmp) / "args.json").read_text()), ["passes", "s.json", "--json"])

    def test_failures_are_one_clear_error(self):
        usage = "usage: manylights <command> [options]\n\nexit status: 0 success, 1 runtime failure, 2 bad input.\n"
        with tempfile.TemporaryDirectory() as tmp:
            cases = [
                (fake_manylights(Path(tmp) / "a", "", 2, 'error: unknown command "passes"\n' + usage),
                 'manylights passes s.json: unknown command "passes"'),
                (fake_manylights(Path(tmp) / "b", "", 1, "error: no GL context\n"),
                 "manylights passes s.json: manylights passes failed with exit status 1"),
                (fake_manylights(Path(tmp) / "c", "passes: gbuffer direct\n", 0), "manylights passes s.json: not JSON"),
                (Path(tmp) / "missing", "manylights passes s.json: manylights passes: cannot run"),
            ]
            for exe, message in cases:
                with self.subTest(message=message):
                    with self.assertRaises(passes.PassOrderError) as cm:
                        passes.pass_order(exe, "s.json")
                    self.assertTrue(str(cm.exception).startswith(message), str(cm.exception))
                    err = io.StringIO()
                    with contextlib.redirect_stderr(err):
                        order = passes.pass_order_or_fallback(exe, "s.json", {}, fallback=("a", "b"))
                    self.assertEqual(order, ["a", "b"])
                    lines = err.getvalue().splitlines()
                    self.assertEqual(len(lines), 1, err.getvalue())
                    self.assertTrue(lines[0].startswith("warning: " + message), lines[0])

    def test_fallback_order_covers_the_benchmarks(self):
        for name in ("gbuffer", "light_shadow", "direct", "rsm", "vpl_sample", "shadow_exact", "ism", "vpl_gather",
                     "ssbc", "composite", "tonemap", "vpl_overlay"):
            self.assertIn(name, passes.FALLBACK_ORDER)

    def test_ordered_pass_names(self):
        rows = [{"passes": {"composite": 1, "direct": 2, "gbuffer": 3, "zeta": 4}}, {"passes": {"alpha": 1, "ssbc": 2}}]
        self.assertEqual(passes.ordered_pass_names(rows, ORDER + ["ssbc"]),
                         ["gbuffer", "direct", "composite", "ssbc", "zeta", "alpha"])


def run_script(name, *args, python_flags=("-S", "-E"), env=None, timeout=60):
    """scripts/NAME.py started directly with this python (by default -S -E: no site-packages, so no numpy)."""
    e = {k: v for k, v in os.environ.items() if k not in (bootstrap.ENV_VENV, bootstrap.ENV_REEXEC)}
    e.update(env or {})
    return subprocess.run([sys.executable, *python_flags, str(SCRIPTS / name), *args], capture_output=True,
                          text=True, timeout=timeout, env=e, cwd=SRC)


class Bootstrap(unittest.TestCase):
    def test_no_venv_one_line_exit_2(self):
        """Every script, with no numpy and MANYLIGHTS_VENV naming no venv: exit 2, one stderr line saying how (or,
        for a script that needs nothing outside the standard library, its usage)."""
        nowhere = "/nonexistent/manylights-build/venv"
        for name in SCRIPT_NAMES:
            with self.subTest(script=name):
                r = run_script(name, "--help", env={bootstrap.ENV_VENV: nowhere})
                if r.returncode == 0 and r.stdout.startswith(f"usage: {name}"):
                    continue
                self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
                self.assertEqual(r.stdout, "")
                lines = r.stderr.splitlines()
                self.assertEqual(len(lines), 1, r.stderr)
                self.assertTrue(lines[0].startswith(f"{name}: needs numpy"), lines[0])
                self.assertIn(f"{nowhere} (MANYLIGHTS_VENV) has no bin/python", lines[0])
                self.assertIn("MANYLIGHTS_PYTHON=ON BUILD_DIR=/nonexistent/manylights-build scripts/setup.sh", lines[0])

    def test_default_message(self):
        self.assertEqual(bootstrap.message("reference.py", ["numpy", "mitsuba"], bootstrap.REPO / "build" / "venv",
                                           False, False),
                         "reference.py: needs numpy/mitsuba from the venv: run MANYLIGHTS_PYTHON=ON scripts/setup.sh "
                         "(creates build/venv)")

    def test_reexecutes_in_the_venv_with_the_same_arguments(self):
        with tempfile.TemporaryDirectory() as tmp:
            venv = Path(tmp) / "venv"
            (venv / "bin").mkdir(parents=True)
            write_exe(venv / "bin", "python", '#!/bin/sh\necho "venv python: $* guard=$MANYLIGHTS_VENV_REEXEC"\nexit 7\n')
            r = run_script("reference.py", "--help", "a b", env={bootstrap.ENV_VENV: str(venv)})
            self.assertEqual(r.returncode, 7, r.stderr)
            self.assertEqual(r.stdout.strip(), f"venv python: {SCRIPTS / 'reference.py'} --help a b guard={venv}")

    def test_a_venv_without_the_modules_stops_once(self):
        """A venv whose python lacks numpy too: re-executed once, then the one line (no loop)."""
        with tempfile.TemporaryDirectory() as tmp:
            venv = Path(tmp) / "venv"
            (venv / "bin").mkdir(parents=True)
            write_exe(venv / "bin", "python", f'#!/bin/sh\nexec {sys.executable} -S -E "$@"\n')
            r = run_script("bench_ism.py", "--help", env={bootstrap.ENV_VENV: str(venv)})
            self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
            lines = r.stderr.splitlines()
            self.assertEqual(len(lines), 1, r.stderr)
            self.assertTrue(lines[0].startswith(f"bench_ism.py: needs numpy/OpenEXR/flip_evaluator, missing from the "
                                                f"venv {venv} (MANYLIGHTS_VENV)"), lines[0])

    def test_nothing_to_do(self):
        bootstrap.require("__main__", "json", "os")      # importable: returns
        bootstrap.require("report", "no_such_module")     # imported by another script: its check, not ours
        self.assertEqual(bootstrap.missing_modules(["json", "no_such_module_xyz"]), ["no_such_module_xyz"])


class ScriptsHelp(unittest.TestCase):
    """Needs the venv: each script started with `python -S` finds it itself ($MANYLIGHTS_VENV, else build/venv)."""

    def test_help(self):
        env = {bootstrap.ENV_VENV: os.environ[bootstrap.ENV_VENV]} if os.environ.get(bootstrap.ENV_VENV) else {}
        for name in SCRIPT_NAMES:
            with self.subTest(script=name):
                r = run_script(name, "--help", env=env, timeout=120)
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertTrue(r.stdout.startswith(f"usage: {name}"), r.stdout[:200])

    def test_report_emitters_bad_sections(self):
        """report_emitters.py --sections outside 1..5: exit 2, one line naming the option, no output folder."""
        env = {bootstrap.ENV_VENV: os.environ[bootstrap.ENV_VENV]} if os.environ.get(bootstrap.ENV_VENV) else {}
        with tempfile.TemporaryDirectory() as tmp:
            for bad in ("7", "1,x", ""):
                with self.subTest(sections=bad):
                    out = Path(tmp) / "report"
                    r = run_script("report_emitters.py", "-o", str(out), "--sections", bad, env=env, timeout=120)
                    self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
                    lines = r.stderr.splitlines()
                    self.assertEqual(len(lines), 1, r.stderr)
                    self.assertIn("--sections", lines[0])
                    self.assertFalse(out.exists())


DEFAULT = ["ParseSize", "Tables", "Errors", "PassOrder", "Bootstrap"]

if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0]] + (sys.argv[1:] or DEFAULT), verbosity=2)
