#!/usr/bin/env python3
"""Emissive surfaces as many lights, anti-aliasing and the energy of unclamped indirect light, each against the
stored Mitsuba 3 references (tests/reference/), in one report.

    build/venv/bin/python scripts/report_emitters.py -o DIR [--exe build/app/manylights] [--quick]

Sections (every render is `manylights render ... --size 128x128` unless said; ours against the reference of the
same scene, size and camera):

  1. gltf_cornell_original_emitter, gltf_cornell_suzanne_emitter (the glTF Cornell boxes lit only by their emissive
     panels): combined vs Mitsuba `full` (energy ratio, relMSE of 4x4-block means) and our direct light (emission +
     direct + emitter_direct) vs Mitsuba `direct` (max_depth 2), for the defaults and for the proof configuration
     (render.samples 16, ssbc.iterations 2; and with render.resample_vpls, 16 VPL sets averaged), with
     vpl_sample.bounces 4 and 8, the defaults without the tail (vpl_sample.tail off), and 2048 VPLs.
  2. gltf_emissive_strength: the mean emission of each of the five quads (ours and Mitsuba's direct over the same
     pixels), in ratio to the first.
  3. Anti-aliasing, cornell_spot: direct (emission + direct) whole-image energy against Mitsuba `direct` at 128x128
     (stored) and 640x480 (rendered once by scripts/reference.py into build/reference-cache/, 256 spp), with
     render.samples 1 and 16; and the outline: the sub-pixel position of every strong vertical edge on the rows of
     the reference (the 50 % crossing between the plateaus 2-3 px either side, from the pixels' coverage), ours
     minus Mitsuba's, mean and mean absolute (px).
  4. Unclamped indirect (b = inf, 4096 VPLs, exact visibility and ISM — at its default ism.depth_bias and at 2 —,
     bounces 4 and 8, render.samples 4; and exact without the tail at 4) against
     Mitsuba `indirect` on cornell_spot and cornell_spot_corner (the spot aimed into an upper corner), and ISM over
     exact.
  5. The integrating sphere lit by an emissive patch (integrating_sphere_emitter): the mean irradiance from the
     emitter and from three bounces against the closed forms Φ/(4πR²) and ρE(1 − ρ³)/(1 − ρ) (vpl_sample.tail off),
     and from three bounces with the tail against every bounce's ρE/(1 − ρ).

Writes DIR/report_emitters.md and DIR/report_emitters.csv; prints the tables. --quick: 32x32 renders and few
configurations (a smoke test; the numbers mean little). --sections 1,4 runs only those sections (default all).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mltools.bootstrap import require  # noqa: E402
require(__name__, "numpy", "OpenEXR")

import numpy as np  # noqa: E402

import metrics as M  # noqa: E402
from mltools import DEFAULT_EXE, ROOT  # noqa: E402
from mltools.errors import BadInput, Failure, run_guarded  # noqa: E402
from mltools.folders import replace_folder  # noqa: E402
from mltools.runner import check_exe, run_exe  # noqa: E402
from mltools.tables import fmt, section, write_csv  # noqa: E402

REF = ROOT / "tests" / "reference"
CACHE = ROOT / "build" / "reference-cache"
PROOF = ["render.samples=16", "ssbc.iterations=2"]


def render(exe, scene, out: Path, size, sets):
    """Renders scene to out (float EXR); returns the wall time of the frame (its stats' cpu_frame_ms, s)."""
    args = ["render", ROOT / "scenes" / f"{scene}.json", "-o", out, "--size", size, "--stats", out.with_suffix(".json"),
            "--set", "output.exr_pixel_type=float"]
    for s in sets:
        args += ["--set", s]
    run_exe(exe, args, f"manylights render {scene}", nice=True, echo=False, pass_stderr=False)
    return json.loads(out.with_suffix(".json").read_text())["cpu_frame_ms"] / 1000.0


def layers(path, names):
    return {n: M.read_exr_layer(path, n)[..., :3].astype(np.float64) for n in names}


def ours_direct(path):
    L = layers(path, ["emission", "direct", "emitter_direct"])
    return L["emission"] + L["direct"] + L["emitter_direct"]


def reference(scene, depth):
    return M.read_exr_layer(REF / f"{scene}.{depth}.exr", depth)[..., :3].astype(np.float64)


def edge_positions(img, rows, threshold):
    """Sub-pixel positions of the strong edges along `rows` of a luminance image: for each local gradient maximum
    above threshold with flat plateaus 2-3 px either side, window x-2..x+3 and position x-2 + Σ (f - b)/(a - b)."""
    out = {}
    h, w = img.shape
    for y in rows:
        f = img[y]
        g = np.abs(np.diff(f))
        for x in range(3, w - 5):
            if g[x] < threshold or g[x] < g[x - 1] or g[x] < g[x + 1]:
                continue
            a, b = f[x - 2], f[x + 3]
            if abs(a - b) < threshold or abs(f[x - 3] - a) > 0.1 * abs(a - b) or abs(f[x + 4] - b) > 0.1 * abs(a - b):
                continue
            out[(y, x)] = (x - 2) + float(np.sum((f[x - 2:x + 4] - b) / (a - b)))
    return out


def outline_offsets(ours, ref):
    lo, lr = M.luminance(ours), M.luminance(ref)
    thr = 0.05 * float(np.percentile(lr, 99))
    r = edge_positions(lr, range(lr.shape[0]), thr)
    d = []
    for (y, x), pr in r.items():
        f = lo[y]
        a, b = f[x - 2], f[x + 3]
        if abs(a - b) < thr:
            continue
        po = (x - 2) + float(np.sum((f[x - 2:x + 4] - b) / (a - b)))
        d.append(po - pr)
    d = np.array(d)
    return (float(d.mean()), float(np.abs(d).mean()), len(d)) if len(d) else (float("nan"), float("nan"), 0)


def reference_640(exe):
    """Mitsuba `direct` of cornell_spot at 640x480 (256 spp), rendered once into the cache."""
    stem = CACHE / "cornell_spot_640x480"
    exr = Path(str(stem) + ".direct.exr")
    if not exr.exists():
        CACHE.mkdir(parents=True, exist_ok=True)
        cmd = [sys.executable, str(ROOT / "scripts" / "reference.py"), str(ROOT / "scenes" / "cornell_spot.json"), "-o",
               str(stem), "--size", "640x480", "--spp", "256", "--depth", "direct", "--seed", "1", "--exr-layers",
               "named", "--quiet"]
        print("+ " + " ".join(cmd), file=sys.stderr)
        if subprocess.run(cmd).returncode != 0:
            raise Failure("scripts/reference.py (cornell_spot 640x480) failed")
    return M.read_exr_layer(exr, "direct")[..., :3].astype(np.float64)


def parse_sections(text: str) -> set[int]:
    """--sections: a comma-separated subset of 1..5."""
    try:
        chosen = {int(x) for x in text.split(",") if x.strip()}
    except ValueError:
        chosen = set()
    if not chosen or not chosen <= {1, 2, 3, 4, 5}:
        raise BadInput(f"--sections: {text!r} is not a comma-separated list of 1 to 5")
    return chosen


def run(args, argv):
    sections = parse_sections(args.sections)
    exe = check_exe(args.exe)
    q = args.quick
    size = "32x32" if q else "128x128"
    t_start = time.monotonic()

    def fill(tmp: Path):
        md, csv_rows = [], []
        header = ["section", "scene", "config", "metric", "value", "goal", "time_s"]

        def record(sec, scene, config, metric, value, goal="", t=None):
            csv_rows.append([sec, scene, config, metric, value, goal, t])

        # 1. Emitter-lit Cornell boxes.
        if 1 in sections:
            body = []
            resampled = PROOF + ["render.resample_vpls=true"]
            configs = [("defaults", []), ("defaults, no tail", ["vpl_sample.tail=off"]),
                       ("bounces 8", ["vpl_sample.bounces=8"]),
                       ("samples 16, ssbc 2", PROOF), ("samples 16, ssbc 2, bounces 8", PROOF + ["vpl_sample.bounces=8"]),
                       ("samples 16 + new VPLs, ssbc 2", resampled),
                       ("samples 16 + new VPLs, ssbc 2, bounces 8", resampled + ["vpl_sample.bounces=8"]),
                       ("samples 16 + new VPLs, ssbc 2, 2048 VPLs", resampled + ["vpl_sample.count=2048"])]
            if q:
                configs = configs[:1]
            for scene in ("gltf_cornell_original_emitter", "gltf_cornell_suzanne_emitter"):
                full, direct = reference(scene, "full"), reference(scene, "direct")
                for name, sets in configs:
                    out = tmp / f"{scene}__{name.replace(' ', '_').replace(',', '')}.exr"
                    t = render(exe, scene, out, size, sets)
                    if q:
                        continue
                    comb = layers(out, ["combined"])["combined"]
                    e_full = M.energy_ratio(comb, full)
                    b4 = M.block_relmse(comb, full, 4)
                    e_dir = M.energy_ratio(ours_direct(out), direct)
                    body.append([f"`{scene}`", name, fmt(e_full, 4), fmt(b4, 2, "e"), fmt(e_dir, 4), fmt(t, 1)])
                    record(1, scene, name, "combined/full energy", e_full, "0.95-1.05", t)
                    record(1, scene, name, "combined/full block4 relMSE", b4, "<=1e-2", t)
                    record(1, scene, name, "direct energy", e_dir, "0.97-1.03", t)
            md += section("1. Lit only by the emissive panels (against Mitsuba, 128x128)",
                          ["scene", "config", "combined / full energy", "4x4-block relMSE", "direct / Mitsuba direct",
                           "frame s"], body,
                          "Goals: energy within 5 %, block relMSE ≤ 1e-2, direct within 3 %. Direct = emission + "
                          "direct + emitter_direct.")

        # 2. Emissive strengths.
        if 2 in sections:
            scene = "gltf_emissive_strength"
            out = tmp / f"{scene}.exr"
            t = render(exe, scene, out, size, [])
            body = []
            if not q:
                em = layers(out, ["emission"])["emission"]
                ref = reference(scene, "direct")
                lum = M.luminance(em)
                mask = lum > 0
                cols = np.where(mask.any(axis=0))[0]
                groups, start = [], cols[0] if len(cols) else 0
                for a, b in zip(cols, list(cols[1:]) + [None]):
                    if b is None or b != a + 1:
                        groups.append((start, a + 1))
                        start = b
                means, rmeans = [], []
                for x0, x1 in groups:
                    m = np.zeros_like(mask)
                    m[:, x0:x1] = mask[:, x0:x1]
                    # The quads' interiors (a pixel away from their outline), where ours and Mitsuba's agree on coverage.
                    inner = m & np.roll(m, 1, 0) & np.roll(m, -1, 0) & np.roll(m, 1, 1) & np.roll(m, -1, 1)
                    means.append(float(lum[inner].mean()))
                    rmeans.append(float(M.luminance(ref)[inner].mean()))
                for i, (mo, mr) in enumerate(zip(means, rmeans)):
                    body.append([str(i + 1), fmt(mo, 3), fmt(mo / means[0], 3), fmt(mr, 3), fmt(mr / rmeans[0], 3)])
                    record(2, scene, "defaults", f"quad {i + 1} ratio", mo / means[0], str(2 ** i), t)
            md += section("2. gltf_emissive_strength: the five quads (mean luminance of their interiors)",
                          ["quad", "ours", "ours / quad 1", "Mitsuba direct", "Mitsuba / quad 1"], body,
                          "Goal: 1 : 2 : 4 : 8 : 16.")

        # 3. Anti-aliasing.
        if 3 in sections:
            body = []
            cases = [("128x128", reference("cornell_spot", "direct"))]
            if not q and not args.no_640:
                cases.append(("640x480", reference_640(exe)))
            for sz, ref in cases:
                for n in (1, 16):
                    out = tmp / f"cornell_spot_aa_{sz}_{n}.exr"
                    t = render(exe, "cornell_spot", out, sz if not q else size, [f"render.samples={n}"])
                    if q:
                        continue
                    d = ours_direct(out)
                    e = M.energy_ratio(d, ref)
                    mean_off, abs_off, edges = outline_offsets(d, ref)
                    body.append(["cornell_spot", sz, str(n), fmt(e, 5), fmt(mean_off, 3), fmt(abs_off, 3), str(edges),
                                 fmt(t, 1)])
                    record(3, "cornell_spot", f"{sz} samples {n}", "direct energy", e, "0.997-1.003", t)
                    record(3, "cornell_spot", f"{sz} samples {n}", "outline offset mean px", mean_off, "<=0.1", t)
                    record(3, "cornell_spot", f"{sz} samples {n}", "outline offset mean abs px", abs_off, "", t)
            md += section("3. Anti-aliasing: direct light against Mitsuba (box filter)",
                          ["scene", "size", "render.samples", "direct energy / Mitsuba", "edge offset (px, mean)",
                           "edge offset (px, mean abs)", "edges", "frame s"], body,
                          "Goals with 16 samples: energy within 0.3 %, the outline within 0.1 px.")

        # 4. Unclamped indirect.
        if 4 in sections:
            body = []
            base = ["vpl_sample.count=4096", "vpl_gather.bound=inf", "render.samples=4"]
            for scene in ("cornell_spot", "cornell_spot_corner"):
                if not (REF / f"{scene}.indirect.exr").exists():
                    continue
                ref = reference(scene, "indirect")
                energies = {}
                for bounces in ((4,) if q else (4, 8)):
                    # The ISM at its default depth bias and at 2 texels (the bias that balances its false shadows
                    # near the corners against its leaks).
                    variants = [("exact", "exact", []), ("ism", "ism", []),
                                ("ism", "ism depth_bias 2", ["ism.depth_bias=2"])]
                    if bounces == 4:
                        variants.append(("exact", "exact no tail", ["vpl_sample.tail=off"]))
                    for vis, label, extra in variants:
                        name = f"{label}, {bounces} bounces"
                        out = tmp / f"{scene}__indirect_{label.replace(' ', '_')}_{bounces}.exr"
                        t = render(exe, scene, out, size, base + [f"vpl_gather.visibility={vis}",
                                                                  f"vpl_sample.bounces={bounces}"] + extra)
                        if q:
                            continue
                        e = M.energy_ratio(layers(out, ["indirect"])["indirect"], ref)
                        energies[(label, bounces)] = e
                        ism = f"{e / energies[('exact', bounces)]:.4f}" if vis == "ism" else ""
                        body.append([f"`{scene}`", name, fmt(e, 4), ism, fmt(t, 1)])
                        record(4, scene, name, "indirect energy / Mitsuba", e, "0.97-1.03", t)
            md += section("4. Unclamped indirect light (4096 VPLs, b = inf) against Mitsuba `indirect`",
                          ["scene", "visibility, bounces", "indirect / Mitsuba", "ISM / exact", "frame s"], body,
                          "Goals: within 3 % of the path-traced indirect energy; ISM within 3 % of exact.")

        # 5. Integrating sphere.
        if 5 in sections:
            rho, e0 = 0.5, np.pi * 400 * 0.05 ** 2 / (4 * np.pi)
            rows = []
            # Three bounces without the tail: ρE(1 − ρ³)/(1 − ρ); with it (the default) every bounce: ρE/(1 − ρ).
            for tail, label, ee in (("off", "3 bounces", e0 * rho * (1 - rho ** 3) / (1 - rho)),
                                    ("on", "3 bounces + tail", e0 * rho / (1 - rho))):
                out = tmp / f"integrating_sphere_emitter_tail_{tail}.exr"
                t = render(exe, "integrating_sphere_emitter", out, "48x48",
                           ["vpl_sample.count=2048", "emitters.count=1024", "vpl_gather.bound=inf",
                            "vpl_sample.bounces=3", f"vpl_sample.tail={tail}"])
                L = layers(out, ["emitter_direct", "indirect"])
                ed = float(L["emitter_direct"][..., 0].mean()) * np.pi / rho
                ei = float(L["indirect"][..., 0].mean()) * np.pi / rho
                if tail == "off":
                    record(5, "integrating_sphere_emitter", label, "direct / closed form", ed / e0, "1", t)
                    rows.append(["from the patch", fmt(ed, 5), fmt(e0, 5), fmt(ed / e0, 4)])
                record(5, "integrating_sphere_emitter", label, "indirect / closed form", ei / ee, "1", t)
                rows.append([label, fmt(ei, 5), fmt(ee, 5), fmt(ei / ee, 4)])
            md += section("5. Integrating sphere lit by an emissive patch (exact visibility, b = inf)",
                          ["term", "ours (irradiance)", "closed form", "ratio"], rows)

        head = ["# Emitters, anti-aliasing and unclamped energy against Mitsuba\n",
                f"- `{' '.join(['scripts/report_emitters.py'] + argv)}`, {os.cpu_count()} CPU cores, "
                f"{time.monotonic() - t_start:.0f} s of wall time" + (" (**--quick**)" if q else "") + ".",
                "- References: tests/reference/ (Mitsuba 3, 1024 spp; README there for the noise floors).\n"]
        (tmp / "report_emitters.md").write_text("\n".join(head + md))
        write_csv(tmp / "report_emitters.csv", header, csv_rows)
        print("\n".join(md))

    return replace_folder(args.output, fill)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description="emitters, anti-aliasing and unclamped indirect energy against the "
                                             "stored Mitsuba references")
    ap.add_argument("-o", "--output", required=True, metavar="DIR")
    ap.add_argument("--exe", default=str(DEFAULT_EXE))
    ap.add_argument("--quick", action="store_true", help="32x32, few configurations (smoke test)")
    ap.add_argument("--no-640", action="store_true", help="skip the 640x480 anti-aliasing case (its reference)")
    ap.add_argument("--sections", default="1,2,3,4,5", metavar="LIST",
                    help="the sections to run, e.g. 4 or 1,4 (default all)")
    args = ap.parse_args(argv)
    return run_guarded(run, args, argv, "report_emitters.md")


if __name__ == "__main__":
    sys.exit(main())
