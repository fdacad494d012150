#!/usr/bin/env python3
"""limits.Settings / limits.SceneValues: every setting at its limits, and scene values at their extremes.

    test_limits.py MANYLIGHTS SOURCE_DIR OUT_DIR {Settings|SceneValues|All} [-j N] [--only KEY]

Settings: generated from the settings registry (`manylights settings --json`). tests/limits/scene.json (64x64, 16
VPLs; a spot light, an emissive quad, a sphere and the smoke medium, so that every pass of the frame runs) is rendered
with one setting changed at a time (with the setting that makes it read, where one must: ENABLED_BY, e.g. ism.* under
vpl_gather.visibility=ism): each numeric setting at its minimum and at its maximum ("inf" where the range
reaches it), every value of an int with listed values, every enum value, both values of a bool, render.size at
1x1 and at its largest. SceneValues: the same scene with one scene value at an extreme: light intensity and material
emission 0, 1e-30 and 1e30, object scales 1e-4 and 1e4, albedo 0 and 1, the camera's field of view near 0 and near
180 degrees, the medium's sigma_t_scale 0 and 1e4, g -0.99 and 0.99, the spot's cone at its narrowest and widest.

Each render must end one of three ways:
  ok      exit 0, and every channel of every layer of the float EXR finite (read here with OpenEXR, independently
          of the renderer's own check);
  refused exit 2 with one error line naming the setting (or the JSON path of the scene value): the value is outside
          what the program supports, and its range must say so;
  memory  exit 1 with one error line saying the frame does not fit the device's memory and naming a setting to
          lower (only for values that size GPU memory, e.g. render.size at its largest).
Anything else (a crash, a NaN, exit 1 for another reason, a hang past 600 s) fails the test. The table (setting,
value, result, seconds) is printed and written to OUT_DIR/limits_<case>.md and .csv.
"""
import argparse
import concurrent.futures
import csv
import json
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
from mltools.bootstrap import require  # noqa: E402
require(__name__, "numpy", "OpenEXR")

import numpy as np  # noqa: E402
import OpenEXR  # noqa: E402

BASE = ["--set", "output.exr_pixel_type=float"]
TIMEOUT_S = 600
# Settings whose largest value is allowed to exceed the device's memory (exit 1 with a message naming the setting).
# Settings read only when another one selects their pass or branch: rendered with that one set too, so that the
# value is used (one setting at a time would otherwise leave e.g. every ism.* setting unread under exact visibility).
ENABLED_BY = {
    "ism.": ["vpl_gather.visibility=ism"],
    "micro.": ["vpl_gather.visibility=micro"],
    "epipolar.": ["media.integrator=epipolar"],
    "media.vpl_transmittance_tile": ["media.vpl_transmittance=atlas"],
    "media.shadow_step": ["media.transmittance=raymarch"],
    "ssbc.scale_refine": ["ssbc.iterations=1", "ssbc.scale=2"],
    "ssbc.": ["ssbc.iterations=1"],
    "vpl_gather.hierarchical_": ["vpl_gather.hierarchical=true"],
    "vpl_sample.bounce_points": ["vpl_sample.bounce_visibility=ism"],
    "vpl_sample.bounce_cut": ["vpl_sample.bounce_visibility=micro"],
    "vpl_overlay.point_size": ["vpl_overlay.show=true"],
}
MEMORY_SIZED = {"render.size", "light_shadow.resolution", "rsm.resolution", "avsm.resolution",
                "shadow_exact.resolution", "vpl_sample.count", "ism.tile_size", "media.max_resolution",
                "vpl_sample.bounce_resolution", "media.vpl_transmittance_tile", "ism.points_per_map",
                "vpl_sample.bounce_points", "micro.tile_size"}


def setting_values(spec):
    """The values one setting is rendered with: its limits and every listed value."""
    t = spec["type"]
    if t == "bool":
        return [True, False]
    if t == "enum":
        return list(spec["choices"])
    if t == "int" and spec.get("choices"):
        return [int(c) for c in spec["choices"]]
    if t == "int2":
        lo, hi = int(spec["min"]), int(spec["max"])
        return [[lo, lo], [hi, hi]]
    lo, hi = spec["min"], spec["max"]
    if t == "int":
        return [int(lo), int(hi)]
    return [float(lo), hi if hi == "inf" else float(hi)]


def value_text(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, list):
        return "x".join(str(x) for x in v)
    return str(v)


def nonfinite(exr_path):
    """Names of the channels with NaN or Inf values (empty: all finite)."""
    bad = []
    f = OpenEXR.File(str(exr_path), separate_channels=True)
    for part in f.parts:
        for name, ch in part.channels.items():
            a = np.asarray(ch.pixels, dtype=np.float64)
            if not np.all(np.isfinite(a)):
                bad.append("%s (%d values)" % (name, int(np.count_nonzero(~np.isfinite(a)))))
    return bad


def classify(r, exr, names, memory_ok):
    errors = [l for l in r.stderr.splitlines() if l.startswith("error:")]
    if r.returncode == 0:
        if not exr.exists():
            return "FAIL", "exit 0 without the EXR"
        bad = nonfinite(exr)
        return ("FAIL", "non-finite: " + ", ".join(bad)) if bad else ("ok", "")
    if r.returncode == 2 and len(errors) == 1 and any(n in errors[0] for n in names):
        return "refused", errors[0]
    if r.returncode == 1 and memory_ok and len(errors) == 1 and "memory" in errors[0] and \
            any(n in errors[0] for n in names):
        return "memory", errors[0]
    tail = (errors[-1] if errors else r.stderr.strip().splitlines()[-1:] or ["(no output)"])
    return "FAIL", "exit %d: %s" % (r.returncode, tail if isinstance(tail, str) else tail[0])


def render(exe, scene, out_dir, tag, extra, names, memory_ok):
    exr = out_dir / (tag + ".exr")
    if exr.exists():
        exr.unlink()
    t0 = time.time()
    try:
        r = subprocess.run([exe, "render", str(scene), "-o", str(exr)] + BASE + extra, capture_output=True,
                           text=True, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return "FAIL", "no answer within %d s" % TIMEOUT_S, TIMEOUT_S
    result, detail = classify(r, exr, names, memory_ok)
    if exr.exists():
        exr.unlink()  # a few MB each: keep only the table
    return result, detail, time.time() - t0


def settings_cases(exe, only):
    specs = json.loads(subprocess.run([exe, "settings", "--json"], capture_output=True, text=True,
                                      check=True).stdout)
    cases = []
    for spec in specs:
        key = spec["key"]
        if only and key not in only:
            continue
        enable = []
        for prefix, sets in ENABLED_BY.items():
            if key.startswith(prefix) and not any(x.startswith(key + "=") for x in sets):
                for x in sets:
                    enable += ["--set", x]
        for v in setting_values(spec):
            cases.append((key, value_text(v), enable + ["--set", "%s=%s" % (key, value_text(v))], [key],
                          key in MEMORY_SIZED))
    return cases


def scene_cases(src, out_dir, only):
    base = json.loads((src / "tests" / "limits" / "scene.json").read_text())
    cases = []

    def variant(label, path, edit):
        if only and label not in only:
            return
        doc = json.loads(json.dumps(base))
        edit(doc)
        f = out_dir / ("scene_" + label.replace("/", "_").replace(" ", "_") + ".json")
        # Written into OUT_DIR: the VDB path is made absolute.
        doc["media"][0]["vdb"] = str((src / "tests" / "limits" / base["media"][0]["vdb"]).resolve())
        f.write_text(json.dumps(doc, indent=1))
        cases.append((label, "", [], [path], False, f))

    for v in (0.0, 1e-30, 1e30, 3e38):  # 3e38: the value the robustness issue found NaN with (now refused)
        variant("light intensity %g" % v, "/lights/0/intensity",
                lambda d, v=v: d["lights"][0].__setitem__("intensity", [v, v, v]))
        variant("emission %g" % v, "/materials/lamp/emission",
                lambda d, v=v: d["materials"]["lamp"].__setitem__("emission", [v, v, v]))
    for v in (1e-4, 1e4):
        variant("object scale %g" % v, "/objects/4/transform/scale",
                lambda d, v=v: d["objects"][4]["transform"].__setitem__("scale", v))
        variant("scene scale %g" % v, "/objects",
                lambda d, v=v: scale_scene(d, v))
    for v in (0.0, 1.0):
        variant("albedo %g" % v, "/materials/white/albedo",
                lambda d, v=v: [m.__setitem__("albedo", [v, v, v]) for m in d["materials"].values()])
    for v in (1e-3, 179.9):
        variant("fov %g" % v, "/camera/fov_y_deg", lambda d, v=v: d["camera"].__setitem__("fov_y_deg", v))
    for v in (0.0, 1e4):
        variant("sigma_t_scale %g" % v, "/media/0/sigma_t_scale",
                lambda d, v=v: d["media"][0].__setitem__("sigma_t_scale", v))
    for v in (-0.99, 0.99):
        variant("g %g" % v, "/media/0/g", lambda d, v=v: d["media"][0].__setitem__("g", v))
    variant("spot cone narrowest", "/lights/0/cutoff_angle_deg",
            lambda d: d["lights"][0].update({"cutoff_angle_deg": 0.01, "beam_width_deg": 0.01}))
    variant("spot cone widest", "/lights/0/cutoff_angle_deg",
            lambda d: d["lights"][0].update({"cutoff_angle_deg": 85, "beam_width_deg": 85}))
    return cases


def scale_scene(doc, s):
    """Everything (objects, light, camera, medium) scaled by s about the origin: the same picture at another scale."""
    for o in doc["objects"]:
        t = o.setdefault("transform", {})
        t["translate"] = [x * s for x in t.get("translate", [0, 0, 0])]
        if o["type"] == "quad":
            o["size"] = [x * s for x in o["size"]]
        elif o["type"] == "sphere":
            o["radius"] *= s
    light = doc["lights"][0]
    light["position"] = [x * s for x in light["position"]]
    light["intensity"] = [x * s * s for x in light["intensity"]]  # the same irradiance at s times the distance
    cam = doc["camera"]
    cam["position"] = [x * s for x in cam["position"]]
    cam["target"] = [x * s for x in cam["target"]]
    m = doc["media"][0]["transform"]
    m["scale"] *= s
    m["translate"] = [x * s for x in m["translate"]]
    doc["media"][0]["sigma_t_scale"] /= s


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("exe")
    ap.add_argument("src", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("case", choices=["Settings", "SceneValues", "All"])
    ap.add_argument("-j", type=int, default=2, help="renders at a time")
    ap.add_argument("--only", action="append", help="a setting key or scene-value label (repeatable)")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    scene = a.src / "tests" / "limits" / "scene.json"
    jobs = []
    if a.case in ("Settings", "All"):
        jobs += [(label, value, extra, names, mem, scene) for label, value, extra, names, mem in
                 settings_cases(a.exe, a.only)]
    if a.case in ("SceneValues", "All"):
        jobs += scene_cases(a.src, a.out, a.only)
    if not jobs:
        print("test_limits: nothing to run", file=sys.stderr)
        return 2
    rows = [None] * len(jobs)
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.j)) as pool:
        futures = {}
        for i, (label, value, extra, names, mem, sc) in enumerate(jobs):
            tag = "%s_r%03d" % (a.case.lower(), i)  # limits.Settings and limits.SceneValues share the folder
            futures[pool.submit(render, a.exe, sc, a.out, tag, extra, names, mem)] = i
        for fut in concurrent.futures.as_completed(futures):
            i = futures[fut]
            result, detail, secs = fut.result()
            label, value = jobs[i][0], jobs[i][1]
            rows[i] = (label, value, result, secs, detail)
            print("%-40s %-14s %-8s %6.1f s  %s" % (label, value, result, secs, detail[:160]), flush=True)
    name = a.case.lower()
    with open(a.out / ("limits_%s.csv" % name), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["setting", "value", "result", "seconds", "detail"])
        w.writerows([(l, v, r, "%.1f" % s, d) for l, v, r, s, d in rows])
    with open(a.out / ("limits_%s.md" % name), "w") as f:
        f.write("| setting | value | result | s | detail |\n|---|---|---|---|---|\n")
        for l, v, r, s, d in rows:
            f.write("| %s | %s | %s | %.1f | %s |\n" % (l, v, r, s, d.replace("|", "/")[:200]))
    failed = [r for r in rows if r[2] == "FAIL"]
    counts = {k: sum(1 for r in rows if r[2] == k) for k in ("ok", "refused", "memory", "FAIL")}
    print("test_limits %s: %d renders: %s" % (a.case, len(rows), ", ".join("%s %d" % kv for kv in counts.items())))
    for l, v, r, s, d in failed:
        print("FAIL %s = %s: %s" % (l, v, d))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
