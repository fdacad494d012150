#!/usr/bin/env python3
"""Command-line tests: bad input (exit 2, one message naming file and field, nothing written), render outputs
and layers, capture determinism and sweeps, golden failure reporting, and the viewer under xvfb-run.

Run by ctest (tests/cli.cmake) as: test_cli.py MANYLIGHTS_EXE SOURCE_DIR [TestCase ...]
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

EXE = None
SRC = None


def run(*args, cwd=None, timeout=300):
    env = dict(os.environ, MANYLIGHTS_NO_PROGRESS="1")
    return subprocess.run([EXE, *args], cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)


def exr_layers(path):
    """Layer names of an EXR, by asking the program itself (manylights compare prints no layer list, so use the
    channel names found in the header bytes)."""
    with open(path, "rb") as f:
        head = f.read(4096)
    names = set()
    for token in head.split(b"\0"):
        if b"." in token and 2 < len(token) < 40:
            layer = token.decode("latin-1").rsplit(".", 1)[0]
            if layer.isidentifier():
                names.add(layer)
    return names


class BadInput(unittest.TestCase):
    """Every file in tests/bad_input/scene_*.json must fail with exit status 2, one error naming the file,
    and leave no output behind."""

    def test_bad_scenes(self):
        bad_dir = os.path.join(SRC, "tests", "bad_input")
        files = sorted(f for f in os.listdir(bad_dir) if f.startswith("scene_") and f.endswith(".json"))
        self.assertGreater(len(files), 20)
        with open(os.path.join(bad_dir, "expected_errors.json")) as f:
            expected = {k: v for k, v in json.load(f).items() if not k.startswith("_")}
        self.assertFalse(set(expected) - set(files), "expected_errors.json names files that do not exist")
        with tempfile.TemporaryDirectory() as tmp:
            for name in files:
                out = os.path.join(tmp, name + ".exr")
                r = run("render", os.path.join(bad_dir, name), "-o", out, "--size", "16x16")
                with self.subTest(file=name):
                    self.assertEqual(r.returncode, 2, r.stderr)
                    self.assertIn(name, r.stderr)
                    self.assertEqual(len([l for l in r.stderr.splitlines() if l.startswith("error:")]), 1, r.stderr)
                    for fragment in expected.get(name, []):
                        self.assertIn(fragment, r.stderr)
                    self.assertFalse(os.path.exists(out))
                    self.assertFalse(os.path.exists(out + ".tmp"))

    def test_bad_command_lines(self):
        scene = os.path.join(SRC, "scenes", "cornell_spot.json")
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "x.exr")
            cases = [
                (["render", scene], "needs -o"),
                (["render", scene, "-o", out, "--size", "0x10"], "--size"),
                (["render", scene, "-o", out, "--set", "direct.nope=1"], "direct.nope"),
                (["render", scene, "-o", out, "--set", "direct.pcf_radius=-1"], "direct.pcf_radius"),
                (["render", scene, "-o", out, "--set", "light_shadow.resolution=1000000000"], "light_shadow.resolution"),
                (["render", scene, "-o", out, "--gl", "vulkan"], "vulkan"),
                (["render", scene, "-o", os.path.join(tmp, "x.jpg")], "x.jpg"),
                (["render", os.path.join(tmp, "missing.json"), "-o", out], "missing.json"),
                (["render", scene, "-o", out, "--layers", "combined,bogus"], "bogus"),
                (["render", scene, "-o", out, "--set", "vpl_sample.count=0"], "vpl_sample.count"),
                (["render", scene, "-o", out, "--set", "vpl_sample.count=1000000000"], "vpl_sample.count"),
                (["render", scene, "-o", out, "--set", "vpl_gather.bound=-1"], "vpl_gather.bound"),
                (["render", scene, "-o", out, "--set", "vpl_gather.bound=infinity"], "vpl_gather.bound"),
                (["render", scene, "-o", out, "--set", "ssbc.iterations=5"], "ssbc.iterations"),
                (["render", scene, "-o", out, "--size", "16x16", "--set", "vpl_sample.count=16384",
                  "--set", "shadow_exact.resolution=512"], "shadow_exact.resolution"),
                (["render", scene, "-o", out, "--set", "vpl_gather.visibility=ism", "--set", "ism.tile_size=48"],
                 "ism.tile_size"),
                (["render", scene, "-o", out, "--set", "vpl_gather.visibility=micro", "--set", "micro.tile_size=48"],
                 "micro.tile_size"),
                (["render", scene, "-o", out, "--set", "micro.cut=0"], "micro.cut"),
                (["render", scene, "-o", out, "--set", "micro.leaf_size=-1"], "micro.leaf_size"),
                (["render", scene, "-o", out, "--set", "vpl_gather.visibility=micr"], "vpl_gather.visibility"),
                (["frobnicate"], "frobnicate"),
            ]
            for args, fragment in cases:
                r = run(*args)
                with self.subTest(args=args):
                    self.assertEqual(r.returncode, 2, r.stderr)
                    self.assertIn(fragment, r.stderr)
                    self.assertFalse(os.path.exists(out))

    def test_bad_capture(self):
        with tempfile.TemporaryDirectory() as tmp:
            scene_rel = os.path.relpath(os.path.join(SRC, "scenes", "cornell_spot.json"), tmp)
            cases = {
                "unknown_key.json": ({"scene": scene_rel, "frames": [{}], "bogus": 1}, "/bogus"),
                "bad_sweep.json": ({"scene": scene_rel, "frames": [{}], "sweep": {"direct.pcf_radius": [1, 99]}},
                                   "/sweep/direct.pcf_radius/1"),
                "bad_output.json": ({"scene": scene_rel, "frames": [{"outputs": ["tiff"]}]}, "/frames/0/outputs/0"),
                "no_frames.json": ({"scene": scene_rel, "frames": []}, "/frames"),
            }
            for name, (body, fragment) in cases.items():
                path = os.path.join(tmp, name)
                with open(path, "w") as f:
                    json.dump(body, f)
                out = os.path.join(tmp, "out_" + name)
                r = run("capture", path, "-o", out)
                with self.subTest(file=name):
                    self.assertEqual(r.returncode, 2, r.stderr)
                    self.assertIn(name, r.stderr)
                    self.assertIn(fragment, r.stderr)
                    self.assertFalse(os.path.exists(out), "nothing may be written for a bad capture")


class Render(unittest.TestCase):
    def test_layers_png_stats(self):
        scene = os.path.join(SRC, "scenes", "cornell_spot.json")
        with tempfile.TemporaryDirectory() as tmp:
            exr, png, stats = (os.path.join(tmp, n) for n in ("o.exr", "o.png", "o.json"))
            r = run("render", scene, "-o", exr, "-o", png, "--size", "64x64", "--stats", stats)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertTrue({"combined", "direct", "albedo", "normal", "depth"} <= exr_layers(exr), exr_layers(exr))
            with open(png, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
            with open(stats) as f:
                s = json.load(f)
            self.assertEqual(s["resolution"], [64, 64])
            self.assertEqual([p["name"] for p in s["passes"]],
                             ["gbuffer", "light_shadow", "direct", "rsm", "vpl_sample", "shadow_exact", "vpl_gather",
                              "ssbc", "composite", "tonemap", "vpl_overlay"])
            self.assertTrue(all(p["gpu_ms"] >= 0 for p in s["passes"]))
            self.assertIn("renderer", s["gl"])
            self.assertEqual(s["settings"]["render.size"], [64, 64])
            # Both GL platforms work and agree.
            r2 = run("render", scene, "-o", os.path.join(tmp, "osmesa.exr"), "--size", "64x64", "--gl", "osmesa")
            self.assertEqual(r2.returncode, 0, r2.stderr)
            c = run("compare", os.path.join(tmp, "osmesa.exr"), exr, "--layer", "direct")
            self.assertEqual(c.returncode, 0, c.stderr)
            self.assertLess(json.loads(c.stdout)["relmse"], 1e-6)

    def test_settings_listed(self):
        r = run("settings")
        self.assertEqual(r.returncode, 0)
        for key in ("render.size", "light_shadow.resolution", "direct.shadow_bias", "direct.pcf_radius",
                    "tonemap.view", "tonemap.exposure", "vpl_overlay.show", "vpl_overlay.point_size"):
            self.assertIn(key, r.stdout)


class Capture(unittest.TestCase):
    def write_capture(self, tmp):
        scene_rel = os.path.relpath(os.path.join(SRC, "scenes", "cornell_spot.json"), tmp)
        body = {
            "scene": scene_rel,
            "settings": {"render.size": [48, 48], "light_shadow.resolution": 256},
            "outputs": ["exr", "png", "stats"],
            "timing": {"warmup": 1, "frames": 2},
            "frames": [{"name": "front"},
                       {"name": "side", "camera": {"position": [2.5, 1.2, 2.5]}, "layers": ["combined"]}],
            "sweep": {"direct.pcf_radius": [0, 2]},
        }
        path = os.path.join(tmp, "cap.json")
        with open(path, "w") as f:
            json.dump(body, f)
        return path

    def test_sweep_and_determinism(self):
        with tempfile.TemporaryDirectory() as tmp:
            cap = self.write_capture(tmp)
            a, b = os.path.join(tmp, "a"), os.path.join(tmp, "b")
            for out in (a, b):
                r = run("capture", cap, "-o", out)
                self.assertEqual(r.returncode, 0, r.stderr)
            with open(os.path.join(a, "capture.json")) as f:
                summary = json.load(f)
            names = [f["name"] for f in summary["frames"]]
            self.assertEqual(names, ["front__direct.pcf_radius=0", "front__direct.pcf_radius=2",
                                     "side__direct.pcf_radius=0", "side__direct.pcf_radius=2"])
            for n in names:
                for ext in (".exr", ".png"):
                    with open(os.path.join(a, n + ext), "rb") as fa, open(os.path.join(b, n + ext), "rb") as fb:
                        self.assertEqual(fa.read(), fb.read(), "capture is not deterministic: " + n + ext)
                self.assertTrue(os.path.exists(os.path.join(a, n + ".stats.json")))
            self.assertEqual(exr_layers(os.path.join(a, names[2] + ".exr")), {"combined"})
            with open(os.path.join(a, "timings.csv")) as f:
                rows = f.read().strip().splitlines()
            self.assertEqual(len(rows), 5)
            self.assertIn("gpu_ms.direct", rows[0])


    def test_sequence_of_an_animated_scene_with_mp4(self):
        """A capture "sequence" of the shipped animated scene: numbered frames at each time step, their times in
        timings.csv, an H.264 yuv420p MP4 of as many frames; render.incremental gives the same frames."""
        with tempfile.TemporaryDirectory() as tmp:
            scene_rel = os.path.relpath(os.path.join(SRC, "scenes", "cornell_spot_motion.json"), tmp)
            body = {"scene": scene_rel,
                    "settings": {"render.size": [33, 25], "vpl_sample.count": 64, "vpl_sample.bounces": 1},
                    "outputs": ["exr"], "layers": ["combined"],
                    "sequence": {"from": 0.0, "to": 1.0, "fps": 3}}
            cap = os.path.join(tmp, "seq.json")
            with open(cap, "w") as f:
                json.dump(body, f)
            out = os.path.join(tmp, "out")
            r = run("capture", cap, "-o", out)
            self.assertEqual(r.returncode, 0, r.stderr)
            names = sorted(n for n in os.listdir(out) if n.endswith(".exr"))
            self.assertEqual(names, ["frame_0000.exr", "frame_0001.exr", "frame_0002.exr"])
            self.assertTrue(os.path.exists(os.path.join(out, "frame_0002.png")))
            with open(os.path.join(out, "timings.csv")) as f:
                rows = [line.split(",") for line in f.read().strip().splitlines()]
            self.assertEqual(rows[0][:3], ["name", "frame", "time"])
            self.assertEqual([round(float(row[2]), 4) for row in rows[1:]], [0.0, 0.3333, 0.6667])
            video = os.path.join(out, "frame.mp4")
            self.assertTrue(os.path.exists(video))
            probe = subprocess.run(["ffprobe", "-v", "error", "-select_streams", "v:0", "-count_frames",
                                    "-show_entries", "stream=codec_name,pix_fmt,nb_read_frames,width,height",
                                    "-of", "json", video], capture_output=True, text=True)
            self.assertEqual(probe.returncode, 0, probe.stderr)
            stream = json.loads(probe.stdout)["streams"][0]
            self.assertEqual((stream["codec_name"], stream["pix_fmt"]), ("h264", "yuv420p"))
            self.assertEqual(int(stream["nb_read_frames"]), 3)
            self.assertEqual((stream["width"], stream["height"]), (34, 26))  # padded to even sizes for 4:2:0
            # The same sequence rendered incrementally: the same pixels.
            body["settings"]["render.incremental"] = True
            body["sequence"]["mp4"] = False
            with open(cap, "w") as f:
                json.dump(body, f)
            inc = os.path.join(tmp, "inc")
            r = run("capture", cap, "-o", inc)
            self.assertEqual(r.returncode, 0, r.stderr)
            for n in names:
                c = run("compare", os.path.join(inc, n), os.path.join(out, n), "--layer", "combined")
                self.assertEqual(c.returncode, 0, c.stderr)
                self.assertEqual(json.loads(c.stdout)["rmse"], 0.0, n)

    def test_render_at_a_time(self):
        with tempfile.TemporaryDirectory() as tmp:
            scene = os.path.join(SRC, "scenes", "cornell_spot_circling.json")
            outs = []
            for t in ("0", "1", "4"):
                outs.append(os.path.join(tmp, t + ".exr"))
                r = run("render", scene, "-o", outs[-1], "--size", "24x24", "--time", t,
                        "--set", "vpl_sample.count=32", "--set", "vpl_sample.bounces=1")
                self.assertEqual(r.returncode, 0, r.stderr)
            differ = json.loads(run("compare", outs[1], outs[0], "--layer", "combined").stdout)["rmse"]
            same = json.loads(run("compare", outs[2], outs[0], "--layer", "combined").stdout)["rmse"]
            self.assertGreater(differ, 1e-3)  # the light moved by a quarter circle
            self.assertEqual(same, 0.0)       # it loops with a 4 s period
            r = run("render", scene, "-o", os.path.join(tmp, "x.exr"), "--time", "soon")
            self.assertEqual(r.returncode, 2)
            self.assertIn("--time", r.stderr)


class Determinism(unittest.TestCase):
    """Bit-identical EXRs: the same command twice; EGL and OSMesa; a capture's frames in either order."""

    SMOKE = ["--size", "48x48", "--set", "vpl_sample.count=64"]
    SPOT = ["--size", "48x48", "--set", "vpl_sample.count=64", "--set", "vpl_gather.visibility=ism",
            "--set", "ssbc.iterations=2", "--set", "vpl_sample.bounce_visibility=ism"]

    def render_bytes(self, tmp, name, scene, args):
        out = os.path.join(tmp, name + ".exr")
        r = run("render", os.path.join(SRC, "scenes", scene), "-o", out, "--set", "output.exr_pixel_type=float",
                *args)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(out, "rb") as f:
            return f.read()

    def test_same_command_twice(self):
        with tempfile.TemporaryDirectory() as tmp:
            for scene, args in (("cornell_smoke.json", self.SMOKE), ("cornell_spot.json", self.SPOT)):
                with self.subTest(scene=scene):
                    a = self.render_bytes(tmp, "a", scene, args)
                    b = self.render_bytes(tmp, "b", scene, args)
                    self.assertEqual(a, b, scene + ": two runs of the same command differ")

    def test_egl_and_osmesa_agree(self):
        with tempfile.TemporaryDirectory() as tmp:
            for scene, args in (("cornell_smoke.json", self.SMOKE), ("cornell_spot.json", self.SPOT)):
                with self.subTest(scene=scene):
                    a = self.render_bytes(tmp, "egl", scene, args + ["--gl", "egl"])
                    b = self.render_bytes(tmp, "osmesa", scene, args + ["--gl", "osmesa"])
                    self.assertEqual(a, b, scene + ": EGL and OSMesa give different EXRs")

    def test_capture_frames_do_not_depend_on_order(self):
        """Frames with different cameras, times and settings (VPL counts, visibility, the medium's VPLs), rendered
        forwards and backwards in one process each: every frame's EXR is the same file."""
        frames = [
            {"name": "a"},
            {"name": "b", "camera": {"position": [0.6, 1.2, 3.5]}, "time": 2.5,
             "settings": {"vpl_sample.count": 32, "vpl_gather.visibility": "ism"}},
            {"name": "c", "settings": {"ssbc.iterations": 1, "media_vpl.enabled": False}},
            {"name": "d", "time": 0.25, "settings": {"vpl_sample.count": 96, "vpl_sample.seed": 7}},
        ]
        with tempfile.TemporaryDirectory() as tmp:
            outs = {}
            for order, fr in (("forward", frames), ("backward", frames[::-1])):
                body = {"scene": os.path.relpath(os.path.join(SRC, "scenes", "cornell_smoke.json"), tmp),
                        "settings": {"render.size": [40, 40], "vpl_sample.count": 64,
                                     "output.exr_pixel_type": "float"},
                        "outputs": ["exr"], "frames": fr}
                path = os.path.join(tmp, order + ".json")
                with open(path, "w") as f:
                    json.dump(body, f)
                outs[order] = os.path.join(tmp, order)
                r = run("capture", path, "-o", outs[order])
                self.assertEqual(r.returncode, 0, r.stderr)
            for f in frames:
                with open(os.path.join(outs["forward"], f["name"] + ".exr"), "rb") as fa, \
                        open(os.path.join(outs["backward"], f["name"] + ".exr"), "rb") as fb:
                    self.assertEqual(fa.read(), fb.read(), "frame %s depends on the frames before it" % f["name"])


class Memory(unittest.TestCase):
    """A frame that does not fit the device's memory: exit 1, one error naming the allocation and the setting to
    lower, no output file (engine/gl/Memory.h). MANYLIGHTS_GPU_MEMORY_MB sets the budget, so the test does not
    depend on this machine's memory; render.size at its largest is also run against the real budget."""

    def check(self, args, fragments, budget_mb=None, may_fit=False):
        env = dict(os.environ, MANYLIGHTS_NO_PROGRESS="1")
        if budget_mb is not None:
            env["MANYLIGHTS_GPU_MEMORY_MB"] = str(budget_mb)
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "x.exr")
            r = subprocess.run([EXE, "render", os.path.join(SRC, "scenes", "cornell_spot.json"), "-o", out, *args],
                               capture_output=True, text=True, timeout=600, env=env)
            if may_fit and r.returncode == 0:
                return  # a device with room for it (not llvmpipe: it refuses a 4 GiB texture)
            self.assertEqual(r.returncode, 1, r.stderr)
            errors = [l for l in r.stderr.splitlines() if l.startswith("error:")]
            self.assertEqual(len(errors), 1, r.stderr)
            for f in ["out of GPU memory", "does not fit the device's memory"] + fragments:
                self.assertIn(f, errors[0])
            self.assertFalse(os.path.exists(out))

    def test_budget_names_the_setting(self):
        cases = [
            (["--size", "4096x4096"], ["gbuffer.", "lower render.size"]),
            (["--size", "64x64", "--set", "light_shadow.resolution=8192"],
             ["light_shadow.distance (8192x8192 r32f, 256.0 MiB)", "lower light_shadow.resolution"]),
            (["--size", "64x64", "--set", "vpl_gather.visibility=ism", "--set", "ism.tile_size=128",
              "--set", "vpl_sample.count=16384"], ["ism.atlas", "ism.tile_size"]),
        ]
        for args, fragments in cases:
            with self.subTest(args=args):
                self.check(args, fragments, budget_mb=200)

    def test_largest_size_against_the_device(self):
        self.check(["--size", "16384x16384", "--set", "vpl_sample.count=16"], ["lower render.size"], may_fit=True)


class Golden(unittest.TestCase):
    def test_failure_writes_evidence(self):
        """A visible change must fail the golden check and leave test, reference and difference images."""
        with tempfile.TemporaryDirectory() as tmp:
            golden = os.path.join(tmp, "golden")
            shutil.copytree(os.path.join(SRC, "tests", "golden"), golden)
            cap = os.path.join(golden, "captures", "cornell_spot.json")
            with open(cap) as f:
                body = json.load(f)
            body["scene"] = os.path.relpath(os.path.join(SRC, "scenes", "cornell_spot.json"), os.path.dirname(cap))
            body["settings"]["direct.shadows"] = False
            with open(cap, "w") as f:
                json.dump(body, f)
            out = os.path.join(tmp, "out")
            r = run("golden", os.path.join(golden, "suite.json"), "--only", "cornell_spot", "--out", out,
                    "--backend", "llvmpipe")  # the references that exist, whatever GL this runs on
            self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
            self.assertIn("FAIL", r.stdout)
            for suffix in ("test.exr", "reference.exr", "diff.png"):
                self.assertTrue(os.path.exists(os.path.join(out, "cornell_spot", "default.combined." + suffix)))


class Viewer(unittest.TestCase):
    def test_runs_frames_under_xvfb(self):
        if shutil.which("xvfb-run") is None:
            self.fail("xvfb-run is missing (scripts/deps-debian.txt installs xvfb)")
        scene = os.path.join(SRC, "scenes", "cornell_spot.json")
        r = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 640x480x24", EXE, "view", scene, "--frames", "5",
                            "--size", "96x96"], capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("viewer: 5 frame(s)", r.stderr)
        self.assertIn("F12", r.stdout)

    def test_hotkeys_under_xvfb(self):
        """--keys presses hotkeys one per frame: buffers, VPL count, bound (through inf), indirect off and on
        (the pass list is rebuilt twice) and the VPL points; each prints its line and the viewer keeps going."""
        if shutil.which("xvfb-run") is None:
            self.fail("xvfb-run is missing (scripts/deps-debian.txt installs xvfb)")
        scene = os.path.join(SRC, "scenes", "cornell_spot.json")
        keys = "89M][.,PIIP1"
        r = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 640x480x24", EXE, "view", scene, "--frames",
                            str(len(keys) + 1), "--size", "64x64", "--set", "vpl_sample.count=256",
                            "--set", "vpl_gather.bound=524288", "--keys", keys],
                           capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        lines = r.stderr.splitlines()
        expected = ["showing indirect", "showing residual", "showing rsm", "vpl_sample.count = 512",
                    "vpl_sample.count = 256", "vpl_gather.bound = inf", "vpl_gather.bound = 64",
                    "vpl_overlay.show = true", "vpl_gather.enabled = false", "vpl_gather.enabled = true",
                    "vpl_overlay.show = false", "showing combined", f"viewer: {len(keys) + 1} frame(s)"]
        found = iter(lines)  # in this order, one line each (other lines, e.g. driver notes, may come between)
        for text in expected:
            self.assertTrue(any(text in line for line in found), f"no line \"{text}\" in order in:\n{r.stderr}")
        self.assertNotIn("error", r.stderr)
        bad = subprocess.run([EXE, "view", scene, "--keys", "~"], capture_output=True, text=True, timeout=60)
        self.assertEqual(bad.returncode, 2, bad.stderr)
        self.assertIn("--keys", bad.stderr)

    def test_animated_scene_plays_and_named_keys(self):
        """An animated scene plays in the viewer; {Space} pauses it, {F12} saves the frame, a bad {Name} is exit 2."""
        if shutil.which("xvfb-run") is None:
            self.fail("xvfb-run is missing (scripts/deps-debian.txt installs xvfb)")
        scene = os.path.join(SRC, "scenes", "cornell_spot_motion.json")
        with tempfile.TemporaryDirectory() as tmp:
            r = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 640x480x24", EXE, "view", scene, "--frames", "4",
                                "--size", "48x48", "--set", "vpl_sample.count=64", "--set", "vpl_sample.bounces=1",
                                "--capture-dir", tmp, "--keys", "{Space}{F12}"],
                               capture_output=True, text=True, timeout=300)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertIn("paused at t = ", r.stderr)
            self.assertTrue(any(n.endswith(".png") for n in os.listdir(tmp)), r.stderr)
        bad = subprocess.run([EXE, "view", scene, "--keys", "{F13}"], capture_output=True, text=True, timeout=60)
        self.assertEqual(bad.returncode, 2, bad.stderr)
        self.assertIn("{F13}", bad.stderr)

    def test_hud_driven_by_xdotool(self):
        """The viewer driven as a person would (xdotool under xvfb-run): mouse look, W held, a click on the HUD's
        "indirect light" checkbox, F1 (HUD off), F12, F1 (HUD on), an X screenshot, Esc. The click turned indirect
        light off; the F12 EXR equals the headless render of the same camera and settings within the golden
        tolerance; the X screenshot (the same still frame, with the HUD) shows the HUD where it is (it differs from
        the F12 image there) and equals the F12 image elsewhere."""
        for tool in ("xvfb-run", "xdotool", "ffmpeg"):
            if shutil.which(tool) is None:
                self.fail(f"{tool} is missing (scripts/deps-debian.txt installs it)")
        scene = os.path.join(SRC, "scenes", "cornell_spot.json")
        with tempfile.TemporaryDirectory() as tmp:
            driver = os.path.join(tmp, "drive.sh")
            with open(driver, "w") as f:
                f.write(f"""#!/bin/bash
set -u
"{EXE}" view "{scene}" --size 480x360 --no-accumulate --set vpl_sample.count=64 --set vpl_sample.bounces=1 \\
    --capture-dir "{tmp}/shots" > "{tmp}/view.out" 2> "{tmp}/view.err" &
pid=$!
win=$(xdotool search --sync --onlyvisible --name manylights | head -1)
sleep 4
xdotool mousemove --window $win 200 150 mousedown 3 sleep 0.5 mousemove --window $win 215 155 sleep 0.5 mouseup 3
xdotool keydown --window $win w; sleep 1.5; xdotool keyup --window $win w
xdotool mousemove --window $win 25 44 click 1
# Wait for what each step says it did (frames take seconds on a loaded machine), not for fixed times.
waitfor() {{ for i in $(seq 1 240); do grep -q "$1" "{tmp}/view.err" && return 0; sleep 0.5; done; return 1; }}
waitfor "vpl_gather.enabled = false (HUD)"
sleep 3
xdotool key --window $win F1
waitfor "HUD hidden"
xdotool key --window $win F12
for i in $(seq 1 240); do ls "{tmp}"/shots/*.camera.json > /dev/null 2>&1 && break; sleep 0.5; done
xdotool key --window $win F1
waitfor "HUD shown"
sleep 8  # a frame with the HUD on (the frames after F12 are the same still frame)
eval $(xdotool getwindowgeometry --shell $win)
ffmpeg -loglevel error -y -f x11grab -video_size 480x360 -i "$DISPLAY+$X,$Y" -frames:v 1 "{tmp}/screen.png"
xdotool key --window $win Escape
wait $pid
echo "viewer exit $?"
""")
            os.chmod(driver, 0o755)
            r = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 640x480x24", driver], capture_output=True, text=True,
                               timeout=300)
            with open(os.path.join(tmp, "view.err")) as f:
                err = f.read()
            self.assertIn("viewer exit 0", r.stdout, r.stdout + r.stderr + err)
            self.assertIn("vpl_gather.enabled = false (HUD)", err)
            self.assertIn("HUD hidden", err)
            shots = sorted(os.listdir(os.path.join(tmp, "shots")))
            stems = {n.split(".")[0] for n in shots}
            self.assertEqual(len(stems), 1, shots)
            stem = os.path.join(tmp, "shots", stems.pop())
            for ext in (".exr", ".png", ".stats.json", ".camera.json"):
                self.assertTrue(os.path.exists(stem + ext), ext)
            with open(stem + ".camera.json") as f:
                camera = json.load(f)["camera"]
            with open(stem + ".stats.json") as f:
                settings = json.load(f)["settings"]
            self.assertFalse(settings["vpl_gather.enabled"])
            self.assertNotEqual(camera["position"], [0, 1, 3.9], "the mouse and W did not move the camera")
            # The headless render of that camera and those settings.
            cap = os.path.join(tmp, "same.json")
            with open(cap, "w") as f:
                json.dump({"scene": scene, "settings": settings, "outputs": ["exr", "png"],
                           "frames": [{"name": "same", "camera": camera}]}, f)
            r = run("capture", cap, "-o", os.path.join(tmp, "headless"))
            self.assertEqual(r.returncode, 0, r.stderr)
            c = run("compare", stem + ".exr", os.path.join(tmp, "headless", "same.exr"), "--layer", "combined")
            self.assertEqual(c.returncode, 0, c.stderr)
            self.assertLessEqual(json.loads(c.stdout)["relmse"], 1e-4)

            def psnr(a, b, crop):
                p = subprocess.run(["ffmpeg", "-hide_banner", "-i", a, "-i", b, "-lavfi",
                                    f"[0:v]crop={crop}[x];[1:v]crop={crop}[y];[x][y]psnr", "-f", "null", "-"],
                                   capture_output=True, text=True)
                self.assertEqual(p.returncode, 0, p.stderr)
                line = [l for l in p.stderr.splitlines() if "PSNR" in l][-1]
                value = line.split("average:")[1].split()[0]
                return float("inf") if value == "inf" else float(value)
            screen, still = os.path.join(tmp, "screen.png"), stem + ".png"
            hud = psnr(screen, still, "250:150:8:8")         # the controls panel, top left
            rest = psnr(screen, still, "150:140:16:205")     # bottom left: neither panel covers it
            self.assertLess(hud, 20.0, "the X screenshot shows no HUD where it should be")
            self.assertGreater(rest, 40.0, "outside the HUD the window should show the frame F12 saved")

    def test_progressive_refinement_equals_render_accumulate(self):
        """A still viewer accumulates a sample a frame (new jitter, new VPLs): its F12 after 4 frames equals
        `render --accumulate 4`, and differs from one sample."""
        if shutil.which("xvfb-run") is None:
            self.fail("xvfb-run is missing (scripts/deps-debian.txt installs xvfb)")
        scene = os.path.join(SRC, "scenes", "cornell_spot.json")
        common = ["--set", "vpl_sample.count=32", "--set", "vpl_sample.bounces=1"]
        with tempfile.TemporaryDirectory() as tmp:
            r = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 640x480x24", EXE, "view", scene, "--frames", "4",
                                "--size", "64x64", "--no-hud", "--capture-dir", tmp, "--keys", "{Wait}{Wait}{Wait}{F12}",
                                *common], capture_output=True, text=True, timeout=300)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            shot = [n for n in os.listdir(tmp) if n.endswith(".exr")]
            self.assertEqual(len(shot), 1, os.listdir(tmp))
            with open(os.path.join(tmp, shot[0].replace(".exr", ".stats.json"))) as f:
                self.assertEqual(json.load(f)["accumulated_samples"], 4)
            for n in (1, 4):
                r = run("render", scene, "-o", os.path.join(tmp, f"acc{n}.exr"), "--size", "64x64", "--accumulate", str(n),
                        *common)
                self.assertEqual(r.returncode, 0, r.stderr)
            same = json.loads(run("compare", os.path.join(tmp, shot[0]), os.path.join(tmp, "acc4.exr"),
                                  "--layer", "combined").stdout)
            self.assertLessEqual(same["relmse"], 1e-6)
            one = json.loads(run("compare", os.path.join(tmp, "acc1.exr"), os.path.join(tmp, "acc4.exr"),
                                 "--layer", "combined").stdout)
            self.assertGreater(one["relmse"], 1e-5, "four samples should differ from one")

    def test_survives_1x1_minimise_and_unmap(self):
        """Driven by xdotool as a person would: the window resized to 1x1 (the frame renders at 1x1), a minimise
        request, unmapped and mapped again, resized back, then Esc. The viewer keeps rendering and exits 0.
        (Xvfb runs no window manager, so the minimise request changes nothing there; the viewer's 0x0-framebuffer
        path, which waits instead of rendering, is what a real desktop's minimise reaches.)"""
        for tool in ("xvfb-run", "xdotool"):
            if shutil.which(tool) is None:
                self.fail(tool + " is missing (scripts/deps-debian.txt installs it)")
        script = r"""
set -u
"$EXE" view "$SCENE" --size 96x96 --set vpl_sample.count=64 2> "$LOG" &
pid=$!
wid=$(timeout 120 xdotool search --sync --onlyvisible --name manylights | head -1)
[ -n "$wid" ] || { kill $pid; exit 3; }
sleep 2
xdotool windowsize "$wid" 1 1; sleep 3
xdotool getwindowgeometry "$wid"
xdotool windowminimize "$wid"; sleep 2
xdotool windowunmap "$wid"; sleep 2
xdotool windowmap "$wid"; sleep 1
xdotool windowsize "$wid" 120 90; sleep 3
xdotool windowfocus "$wid"; sleep 0.5
xdotool key Escape
wait $pid
"""
        with tempfile.TemporaryDirectory() as tmp:
            log = os.path.join(tmp, "viewer.log")
            env = dict(os.environ, EXE=EXE, SCENE=os.path.join(SRC, "scenes", "cornell_spot.json"), LOG=log)
            r = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 640x480x24", "bash", "-c", script],
                               capture_output=True, text=True, timeout=300, env=env)
            with open(log) as f:
                viewer = f.read()
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr + viewer)
            self.assertIn("Geometry: 1x1", r.stdout)
            self.assertRegex(viewer, r"viewer: [1-9][0-9]* frame\(s\)")
            self.assertNotIn("error", viewer)

    def test_vpl_overlay_draws_on_the_display_image_only(self):
        scene = os.path.join(SRC, "scenes", "cornell_spot.json")
        with tempfile.TemporaryDirectory() as tmp:
            outs = {}
            for show in ("false", "true"):
                png, exr = os.path.join(tmp, show + ".png"), os.path.join(tmp, show + ".exr")
                r = run("render", scene, "-o", png, "-o", exr, "--size", "64x64", "--set", "vpl_sample.count=64",
                        "--set", "vpl_overlay.show=" + show, "--set", "vpl_overlay.point_size=3")
                self.assertEqual(r.returncode, 0, r.stderr)
                with open(png, "rb") as f:
                    outs[show] = f.read()
            self.assertNotEqual(outs["false"], outs["true"], "vpl_overlay.show=true drew nothing on the PNG")
            c = run("compare", os.path.join(tmp, "true.exr"), os.path.join(tmp, "false.exr"), "--layer", "combined")
            self.assertEqual(c.returncode, 0, c.stderr)
            self.assertEqual(json.loads(c.stdout)["rmse"], 0.0, "the overlay must not touch the radiance layers")


if __name__ == "__main__":
    EXE, SRC = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    unittest.main(argv=[sys.argv[0]] + sys.argv[3:], verbosity=2)
