#!/usr/bin/env python3
"""Participating media against the Mitsuba reference: run media capture scripts, compare every frame's direct light
and single scattering with the stored max_depth-2 reference, write a report with a scan-line plot through the
medium.

    build/venv/bin/python scripts/report_media.py CAPTURE.json [CAPTURE.json ...] -o DIR
                          [--references tests/reference] [--exe build/app/manylights] [--set KEY=VALUE ...]
                          [--row N | --height Y] [--keep-exr]

Each capture is rendered with `manylights capture CAPTURE.json -o DIR/capture/<capture> [--set ...]` (the --set
values apply to every frame, after the script's own: for investigations such as media.step or media.transmittance).
Its scene must have media and references <stem>.direct.exr and <stem>.full.exr (tests/reference/, see its
README); frames must use the scene's camera and the reference size, and have the layers emission, direct,
transmittance, media_single and combined. Comparisons per frame:

    direct+media   ours = emission + transmittance * direct + media_single   vs   reference `direct` (Mitsuba
                   volpath, max_depth 2: direct light on surfaces and single scattering, both attenuated by the
                   medium toward the camera and toward the light)
    full           our `combined` vs reference `full` (all orders; for information: multiple scattering in the
                   medium and its bias compensation are measured by scripts/report_media_multiple.py)
and, unless --no-decompose, the reference `direct` split in its two terms by one more Mitsuba render, made here with
scripts/reference.py's code, the stored reference's spp, seed and chunks: the scene with the media's albedo 0 (the
same extinction, no scattering), whose `direct` is emission + T_cam * direct light (the camera ray's delta tracking
draws the same random numbers in both renders, so the surfaces' noise cancels in the difference):
    surfaces       ours emission + transmittance * direct   vs   the albedo-0 reference
    single         ours media_single                        vs   reference direct - the albedo-0 reference
(the total energy is mostly the lit floor's: these two say which term an error is in).

Metrics (scripts/metrics.py), every pixel and channel weighted equally:
    relMSE          mean((ours - ref)^2 / (ref^2 + 0.01))
    block relMSE    4x4-block relMSE: both images averaged over non-overlapping 4x4 pixel blocks (128x128 -> 32x32
                    blocks), then relMSE of the block images, mean over blocks and channels of
                    (O_b - R_b)^2 / (R_b^2 + 0.01) with O_b, R_b the blocks' mean radiance. What averages out within
                    4x4 pixels does not count: the reference's noise, our jitter noise, and edge anti-aliasing (we
                    sample pixel centres, the reference integrates pixel areas).
    FLIP            mean LDR-FLIP (both images clamped to [0, 1] and sRGB-encoded) and mean HDR-FLIP
    energy          sum(ours) / sum(ref); also over the medium's pixels (ours T_cam < 0.999) and the others
Goals (the media issue): |energy - 1| <= 3 % and 4x4-block relMSE <= 5e-3 for direct+media; the table also
applies them to `single` alone (single scattering is a small part of the image's energy, so the whole-image
numbers can hide a large error in it).

Scan-line plot (DIR/scanline.png): one image row through the medium, by default the row that shows the world height
--height (1.0 m) at the camera target (x, z): every frame's direct+media against the reference (mean of R, G, B),
our two terms (transmittance * direct, media_single) of the first frame and the reference's single scattering
alone; below, ours / reference of the 4x4-block means along the block row holding that row.

DIR gets report.md (also the table on stdout), results.csv, scanline.png, strips/ (per frame: ours | reference |
LDR-FLIP | signed relative difference (ours - ref) / (ref + 0.05), blue -25 % .. red +25 %) and capture/<capture>/
(capture.json, timings.csv, stats; the EXRs only with --keep-exr), written through a temporary folder next to DIR.

Check: frames that differ only in media.transmittance (how the lights' transmittance is found) must have the same
T_cam (`transmittance` layer, within 1e-3); where they do not, the report warns (a march cut short).

Exit status: 0 success (also when a goal is missed: the report says so), 1 runtime failure, 2 bad input.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from mltools.bootstrap import require
require(__name__, "numpy", "OpenEXR", "flip_evaluator", "matplotlib", "PIL", "mitsuba", "drjit")

import numpy as np  # noqa: E402

import metrics  # noqa: E402
from mltools import DEFAULT_EXE, ROOT  # noqa: E402
from mltools.errors import BadInput, Failure, run_guarded  # noqa: E402
from mltools.folders import replace_folder  # noqa: E402
from mltools.images import colours, ratio_axis, safe_name, save_png, strip, to_display  # noqa: E402
from mltools.inputs import load_json  # noqa: E402
from mltools.media import MEDIUM_T, check_media_capture, medium_mask, scan_row  # noqa: E402
from mltools.runner import check_exe, run_exe, script_command  # noqa: E402
from mltools.tables import fmt as table_fmt, markdown_table, text_table, write_csv  # noqa: E402

LAYERS = ("combined", "direct", "emission", "transmittance", "media_single")
BLOCK = 4
GOAL_ENERGY = 0.03
GOAL_BLOCK_RELMSE = 5e-3
# The goals are on direct+media; they are also shown for single scattering alone, which is ~6 % of
# cornell_smoke's energy: a whole-image energy ratio hides a large error there.
GOAL_COMPARISONS = ("direct+media", "single")
DIFF_RANGE = 0.25         # strips: signed relative difference shown from -25 % to +25 %
T_CAM_CONSISTENCY = 1e-3  # frames that differ only in media.transmittance must have the same T_cam


# ------------------------------------------------------------------------------------------------------------ input

def check_capture(path: Path, refs: Path, ref_index: dict) -> dict:
    return check_media_capture(path, refs, ref_index, LAYERS, ("direct", "full"))


# ------------------------------------------------------------------------------------------------------ metrics

def fmt(v, kind="e"):
    """A report cell: "e" scientific, "ms" 2 decimals, "f" 4 decimals (mltools.tables.fmt)."""
    return table_fmt(v, 2, "f") if kind == "ms" else table_fmt(v, 4, "e" if kind == "e" else "f")


def compare(ours, ref, mask):
    flip_ldr, map_ldr = metrics.flip_eval(ours, ref, hdr=False)
    flip_hdr, _ = metrics.flip_eval(ours, ref, hdr=True)
    out = {"relmse": metrics.relmse(ours, ref), "block_relmse": metrics.block_relmse(ours, ref, BLOCK),
           "flip_ldr": flip_ldr, "flip_hdr": flip_hdr, "energy_ratio": metrics.energy_ratio(ours, ref),
           "rmse": metrics.rmse(ours, ref), "medium_pixels": int(mask.sum())}
    if mask.any():
        out["medium_energy_ratio"] = metrics.energy_ratio(ours, ref, mask)
        out["medium_relmse"] = metrics.relmse(ours, ref, mask)
    else:
        out["medium_energy_ratio"] = out["medium_relmse"] = float("nan")
    out["other_energy_ratio"] = metrics.energy_ratio(ours, ref, ~mask) if (~mask).any() else float("nan")
    return out, map_ldr


def meets_goals(m) -> bool:
    return abs(m["energy_ratio"] - 1) <= GOAL_ENERGY and m["block_relmse"] <= GOAL_BLOCK_RELMSE


# ------------------------------------------------------------------------------------------------------- images

def plot_scanline(path: Path, row: int, row_note: str, ref_row, ref_band, frames, ref_single_row=None):
    """Top: image row `row` (mean of R, G, B): the reference, every frame (label, ours_row, band, t_direct_row,
    single_row), our two terms of the first frame, and the reference's single scattering alone when the
    decomposition was made (ref_single_row). Bottom: ours / reference of the 4x4-block means along the block row
    that holds `row` (ref_band, band: W/4 values), where the reference is above 2 % of its largest block."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    x = np.arange(len(ref_row))
    xb = (np.arange(len(ref_band)) + 0.5) * BLOCK - 0.5
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 7.5), sharex=True, constrained_layout=True,
                               gridspec_kw={"height_ratios": [3, 2]})
    a.plot(x, ref_row, color="black", lw=2.4, label="reference direct (Mitsuba volpath, max_depth 2)")
    if ref_single_row is not None:
        a.plot(x, ref_single_row, color="grey", lw=1.4, ls=":",
               label="reference single scattering alone (direct − albedo-0 render)")
    cmap = plt.get_cmap("tab10")
    styles = ["-", "--", "-.", ":"]
    lit = ref_band > 0.02 * ref_band.max()
    for i, (label, ours, band, _t_direct, _single) in enumerate(frames):
        a.plot(x, ours, color=cmap(i), lw=1.1, ls=styles[i % 4], alpha=0.85, label=f"ours: {label}")
        b.plot(xb[lit], band[lit] / ref_band[lit], color=cmap(i), lw=1.2, ls=styles[i % 4], marker="o", ms=3,
               label=label)
    label, _ours, _band, t_direct, single = frames[0]
    a.plot(x, t_direct, color="tab:brown", lw=0.9, ls="--", label=f"ours, transmittance × direct ({label})")
    a.plot(x, single, color="tab:olive", lw=0.9, ls=":", label=f"ours, media_single ({label})")
    a.set_ylabel("radiance (mean of R, G, B)")
    a.set_title(f"row {row} {row_note}")
    a.legend(fontsize=7, loc="upper left")
    a.grid(alpha=0.3)
    ratio_axis(b, row, BLOCK, GOAL_ENERGY, (0.8, 1.2), 7)
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------------------- run

def run(args, argv):
    refs = Path(args.references)
    ref_index = load_json(refs / "references.json", "reference index")
    check_exe(args.exe)
    caps = [check_capture(Path(c), refs, ref_index) for c in args.captures]
    stems = [Path(c).stem for c in args.captures]
    if len(set(stems)) != len(stems):
        raise BadInput("two capture scripts have the same file name: " + ", ".join(args.captures))
    return replace_folder(args.output, lambda tmp: build(args, argv, caps, tmp))


def build(args, argv, caps, tmp: Path):
    (tmp / "strips").mkdir()
    rows, strips, scan, gl, warnings = [], [], None, {}, []
    for cap in caps:
        cdir = tmp / "capture" / cap["path"].stem
        cdir.parent.mkdir(exist_ok=True)
        extra = [a for kv in args.set for a in ("--set", kv)]
        run_exe(args.exe, ["capture", cap["path"], "-o", cdir] + extra, f"manylights capture {cap['path']}")
        try:
            summary = json.loads((cdir / "capture.json").read_text())
        except (OSError, ValueError) as e:
            raise Failure(f"{cdir / 'capture.json'}: {e}") from None
        gl = gl or summary.get("gl", {})
        ref_d = metrics.read_exr_layer(Path(args.references) / f"{cap['stem']}.direct.exr", "direct").astype(np.float64)
        ref_f = metrics.read_exr_layer(Path(args.references) / f"{cap['stem']}.full.exr", "full").astype(np.float64)
        ref_absorb = None if args.no_decompose else absorbing_reference(args, cap, ref_d.shape, tmp)
        h = ref_d.shape[0]
        row = args.row if args.row is not None else scan_row(cap["scene"]["camera"], h, args.height)
        if not 0 <= row < h:
            raise BadInput(f"--row {row} is outside the image (0 .. {h - 1})")
        scan_frames, seen, t_cams = [], {}, {}
        for fr in summary["frames"]:
            exr = cdir / fr["files"]["exr"]
            L = {l: metrics.read_exr_layer(exr, l)[..., :3].astype(np.float64) for l in LAYERS}
            if L["direct"].shape != ref_d.shape:
                raise BadInput(f"{cap['path']}: frame {fr['name']}: {L['direct'].shape[1]}x{L['direct'].shape[0]} "
                               f"differs from the reference {ref_d.shape[1]}x{ref_d.shape[0]}")
            t_direct = L["transmittance"] * L["direct"]
            ours = L["emission"] + t_direct + L["media_single"]
            medium = medium_mask(L["transmittance"])
            key = ours.tobytes()
            same_as = seen.get(key)
            seen.setdefault(key, fr["name"])
            others = tuple(sorted((k, v) for k, v in fr.get("sweep", {}).items() if k != "media.transmittance"))
            t_cams.setdefault(others, []).append((fr["name"], L["transmittance"]))
            config = f"{cap['stem']}/{fr['name']}"
            images = []
            comps = [("direct+media", ours, ref_d), ("full", L["combined"], ref_f)]
            if ref_absorb is not None:
                comps += [("surfaces", L["emission"] + t_direct, ref_absorb),
                          ("single", L["media_single"], ref_d - ref_absorb)]
            for comp, o, ref in comps:
                m, flip_map = compare(o, ref, medium)
                rows.append({"configuration": config, "scene": cap["stem"], "frame": fr["frame"], "name": fr["name"],
                             "sweep": fr.get("sweep", {}), "comparison": comp, "gpu_total_ms": fr["gpu_total_ms"],
                             "gpu_ms": fr["gpu_ms"], "identical_to": same_as, **m})
                if comp == "direct+media":
                    diff = (o - ref).mean(-1) / (ref.mean(-1) + 0.05)
                    images = [to_display(o), to_display(ref), colours(flip_map, "magma", 0, 1),
                              colours(diff, "coolwarm", -DIFF_RANGE, DIFF_RANGE)]
            sname = safe_name(config.replace("/", "__")) + ".png"
            save_png(tmp / "strips" / sname, strip(images))
            strips.append((config, sname))
            label = ", ".join(f"{k.split('.')[-1]}={v}" for k, v in sorted(fr.get("sweep", {}).items())) or fr["name"]
            scan_frames.append((label, ours[row].mean(-1), metrics.block_mean(ours, BLOCK)[row // BLOCK].mean(-1),
                                t_direct[row].mean(-1), L["media_single"][row].mean(-1)))
        if scan is None:
            cam = cap["scene"]["camera"]
            note = (f"of {h} (the world height {args.height} m at the camera target's x, z)" if args.row is None
                    else f"of {h}")
            plot_scanline(tmp / "scanline.png", row, f"{note}, {cap['stem']}", ref_d[row].mean(-1),
                          metrics.block_mean(ref_d, BLOCK)[row // BLOCK].mean(-1), scan_frames,
                          None if ref_absorb is None else (ref_d - ref_absorb)[row].mean(-1))
            scan = {"row": row, "capture": cap["stem"], "camera": cam}
        for group in t_cams.values():
            for name, t in group[1:]:
                d = float(np.abs(t - group[0][1]).max())
                if d > T_CAM_CONSISTENCY:
                    warnings.append(f"`{cap['stem']}/{name}`: T_cam differs from `{cap['stem']}/{group[0][0]}` by up "
                                    f"to {d:.3g}, though only media.transmittance (light-side transmittance) differs "
                                    "between them: a camera march was cut short (on llvmpipe every loop iteration of "
                                    "one shader invocation counts against one limit of 65535, Mesa's "
                                    "LP_MAX_TGSI_LOOP_ITERATIONS, and raymarch nests the shadow march in the camera "
                                    "march)")
        if not args.keep_exr:
            for f in cdir.glob("*.exr"):
                f.unlink()
    header, body = table(rows)
    print(text_table(header, body))
    write_results(rows, tmp / "results.csv")
    for w in warnings:
        print("warning: " + w.replace("`", ""), file=sys.stderr)
    write_markdown(args, argv, caps, rows, strips, scan, gl, header, body, tmp / "report.md", warnings)


def absorbing_reference(args, cap, shape, tmp: Path):
    """The stored reference's `direct` rendered again with the media's albedo 0 (reference.py's scene, media and
    integrator; the same spp, seed and chunks as references.json records, so that the camera rays draw the same
    random numbers)."""
    import time
    import mitsuba as mi
    import reference as R
    info = cap["info"]
    spp, seed, chunk = int(info.get("spp", 1024)), int(info.get("seed", 1)), 64
    scene = R.parse_scene(cap["scene_file"])
    R.choose_variant()
    t0 = time.time()
    media_dir = tmp / "absorbing_media"
    R.export_media(cap["scene_file"], args.exe, media_dir)
    media = R.load_media(media_dir, scene)
    for m in media:
        m.albedo = np.zeros(3)   # extinction unchanged, no scattering
    h, w = shape[:2]
    ms = R.build_mitsuba_scene(scene, (w, h), chunk, media)
    integ = mi.load_dict(R.integrator_dict("direct", True))
    acc, done, ci = np.zeros((h, w, 3)), 0, 0
    while done < spp:
        n = min(chunk, spp - done)
        img = mi.render(ms, integrator=integ, spp=n, seed=(seed * 1000003 + ci) & 0xFFFFFFFF)   # as reference.py
        acc += np.array(img, np.float64)[..., :3] * n
        done += n
        ci += 1
    for f in media_dir.iterdir():
        f.unlink()
    media_dir.rmdir()
    print(f"  (albedo-0 reference of {cap['stem']}: {spp} spp, {time.time() - t0:.0f} s)", file=sys.stderr)
    cap["absorbing"] = {"spp": spp, "seed": seed}
    return acc / spp


def table(rows):
    header = ["configuration", "vs ref", "GPU ms", "media_single ms", "relMSE", f"{BLOCK}x{BLOCK}-block relMSE",
              "FLIP LDR", "FLIP HDR", "energy", "medium energy", "other energy", "goals"]
    body = []
    for r in rows:
        goal = ("met" if meets_goals(r) else "missed") if r["comparison"] in GOAL_COMPARISONS else ""
        body.append([r["configuration"], r["comparison"], fmt(r["gpu_total_ms"], "ms"),
                     fmt(r["gpu_ms"].get("media_single", float("nan")), "ms"), fmt(r["relmse"]),
                     fmt(r["block_relmse"]), fmt(r["flip_ldr"], "f"), fmt(r["flip_hdr"], "f"),
                     fmt(r["energy_ratio"], "f"), fmt(r["medium_energy_ratio"], "f"), fmt(r["other_energy_ratio"], "f"),
                     goal])
    return header, body


def write_results(rows, path):
    keys = sorted({k for r in rows for k in r["sweep"]})
    passes = []
    for r in rows:
        passes += [p for p in r["gpu_ms"] if p not in passes]
    cols = (["configuration", "scene", "frame"] + keys + ["comparison", "gpu_total_ms"] + [f"gpu_ms.{p}" for p in passes]
            + ["relmse", "block4_relmse", "flip_ldr", "flip_hdr", "energy_ratio", "medium_pixels", "medium_relmse",
               "medium_energy_ratio", "other_energy_ratio", "rmse", "goals_met", "identical_to"])

    def num(v):
        return None if isinstance(v, float) and math.isnan(v) else v

    body = [[r["configuration"], r["scene"], r["frame"]] + [r["sweep"].get(k, "") for k in keys]
            + [r["comparison"], float(r["gpu_total_ms"])] + [r["gpu_ms"].get(p) for p in passes]
            + [num(r[c]) for c in ("relmse", "block_relmse", "flip_ldr", "flip_hdr", "energy_ratio", "medium_pixels",
                                   "medium_relmse", "medium_energy_ratio", "other_energy_ratio", "rmse")]
            + [int(meets_goals(r)) if r["comparison"] in GOAL_COMPARISONS else None, r["identical_to"] or ""]
            for r in rows]
    write_csv(path, cols, body)


def command_line(argv):
    return script_command("report_media.py", argv)


def write_markdown(args, argv, caps, rows, strips, scan, gl, header, body, path, warnings=()):
    L = ["# Participating media against the Mitsuba reference\n", "Made with one command, from the repository root:\n",
         f"```sh\n{command_line(argv)}\n```\n", "## How the numbers were made\n"]
    L.append(f"- **Renderer**: GL `{gl.get('renderer', '?')}` (`{gl.get('platform', '?')}`); GPU times are medians "
             f"of {caps[0]['timing'].get('frames', '?')} timed frames after {caps[0]['timing'].get('warmup', '?')} "
             "warm-up (on llvmpipe read only ratios)." + (f" Settings given to every frame: `{' '.join(args.set)}`."
                                                          if args.set else ""))
    for cap in caps:
        i = cap["info"]
        nf, nb = i.get("noise_floor_relmse", {}), i.get("noise_floor_block4_relmse", {})
        L.append(f"- **Reference** `{cap['stem']}`: Mitsuba {i.get('mitsuba')} `{i.get('variant')}`, "
                 f"`{i.get('integrator', 'path')}`, {i.get('spp')} spp, {i.get('size')}; its noise floor (relMSE "
                 f"against the converged image) direct {nf.get('direct', float('nan')):.1e}, "
                 f"4x4-block {nb.get('direct', float('nan')):.1e}; full {nf.get('full', float('nan')):.1e}, "
                 f"4x4-block {nb.get('full', float('nan')):.1e}.")
    L.append("- **direct+media** = our `emission + transmittance × direct + media_single` against the reference "
             "`direct` (volpath max_depth 2: direct light on surfaces + single scattering, attenuated by the medium "
             "both ways). **full** = our `combined` against the reference `full` (all orders; for information: "
             "multiple scattering in the medium and its compensation are measured by "
             "`scripts/report_media_multiple.py`).")
    L.append(f"- **Metrics**: relMSE = mean((ours − ref)² / (ref² + {metrics.RELMSE_EPSILON})); **{BLOCK}x{BLOCK}-block "
             f"relMSE** = the same on both images averaged over non-overlapping {BLOCK}×{BLOCK} pixel blocks (what "
             "averages out within a block — reference noise, our jitter, edge anti-aliasing — does not count); mean "
             "FLIP LDR and HDR; energy = sum(ours) / sum(ref), also over the medium's pixels (our T_cam < "
             f"{MEDIUM_T}) and the others.")
    if any(r["comparison"] == "single" for r in rows):
        L.append("- **surfaces** and **single**: the reference `direct` split in its two terms by a second Mitsuba "
                 "render of the scene with the media's albedo 0 (same extinction, no scattering; the stored "
                 "reference's spp and seeds, so the camera rays' noise cancels): **surfaces** = our `emission + "
                 "transmittance × direct` against that render, **single** = our `media_single` against reference "
                 "`direct` − that render.")
    L.append(f"- **Goals** (direct+media, the issue's): |energy − 1| ≤ {GOAL_ENERGY:.0%} and {BLOCK}x{BLOCK}-block "
             f"relMSE ≤ {GOAL_BLOCK_RELMSE:g}; the `goals` column applies them to `single` too, since single "
             "scattering is a small share of the image's energy and the whole-image numbers can hide a large error "
             "in it.")
    same = [r for r in rows if r["identical_to"] and r["comparison"] == "direct+media"]
    for r in same:
        L.append(f"- `{r['configuration']}` gives **the same image** as `{r['identical_to']}` (bit for bit): the "
                 "setting it sweeps made no difference in this build.")
    for w in warnings:
        L.append(f"- **Warning**: {w}.")
    L.append("\n## Results\n")
    L.append(markdown_table(header, body))
    L.append("\n### GPU time per pass (median ms)\n")
    passes = []
    for r in rows:
        passes += [p for p in r["gpu_ms"] if p not in passes]
    L.append(markdown_table(["configuration", "frame"] + passes,
                            [[r["configuration"], fmt(r["gpu_total_ms"], "ms")]
                             + [fmt(r["gpu_ms"].get(p, float("nan")), "ms") for p in passes]
                             for r in rows if r["comparison"] == "direct+media"]))
    if scan:
        L.append(f"\n## Scan line\n\nRow {scan['row']} of `{scan['capture']}` (mean of R, G, B): every frame's "
                 "direct+media against the reference, our two terms for the first frame (and the reference's "
                 "single scattering alone, with the decomposition); below, ours / reference of the "
                 f"{BLOCK}x{BLOCK}-block means along the block row holding it (dashed: ±{GOAL_ENERGY:.0%})."
                 "\n\n![scan line](scanline.png)\n")
    L.append("## Image strips\n\nPer frame: ours (direct+media) | reference direct | LDR-FLIP (magma, 0 – 1) | "
             f"(ours − ref) / (ref + 0.05), blue −{DIFF_RANGE:.0%} … red +{DIFF_RANGE:.0%}. Linear radiance clamped to "
             "[0, 1], sRGB-encoded.\n")
    for config, sname in strips:
        L.append(f"- `{config}`: ![{config}](strips/{sname})")
    L.append("")
    path.write_text("\n".join(L))


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description="participating media: capture, compare direct + single scattering with "
                                             "the max_depth-2 reference, report (see the script's docstring)")
    ap.add_argument("captures", nargs="+", metavar="CAPTURE.json")
    ap.add_argument("-o", "--output", required=True, metavar="DIR")
    ap.add_argument("--references", default=str(ROOT / "tests" / "reference"))
    ap.add_argument("--exe", default=str(DEFAULT_EXE))
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a setting for every frame (manylights capture --set), e.g. media.step=0.5")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--row", type=int, help="the scan line's image row (0 = top)")
    g.add_argument("--height", type=float, default=1.0,
                   help="the scan line shows this world height (m) at the camera target's x, z (default 1.0)")
    ap.add_argument("--keep-exr", action="store_true", help="keep the capture's EXRs in DIR/capture")
    ap.add_argument("--no-decompose", action="store_true",
                    help="skip the albedo-0 Mitsuba render that splits the reference into surfaces and single "
                         "scattering")
    args = ap.parse_args(argv)
    return run_guarded(run, args, argv, "report.md")


if __name__ == "__main__":
    sys.exit(main())
