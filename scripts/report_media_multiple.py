#!/usr/bin/env python3
"""Multiple scattering in the medium and its bias compensation against the Mitsuba reference (all orders): run one
capture script whose frames differ in the bound b and the compensation, compare every frame's combined picture with
the stored reference `full`, check bounded + residual = unbounded, write a report with a scan-line plot.

    build/venv/bin/python scripts/report_media_multiple.py [CAPTURE.json] -o DIR
                          [--references tests/reference] [--exe build/app/manylights] [--set KEY=VALUE ...]
                          [--row N | --height Y] [--scan-bound B] [--keep-exr]

CAPTURE.json defaults to scenes/captures/report_smoke_multiple.json (cornell_smoke at the reference size 128x128:
unclamped b = inf; clamped b = 1, 4, 16 with media_compensation.iterations = 0; compensated b = 1, 4, 16 with 2
iterations; compensated b = 4 with media_compensation.transmittance = average). It is rendered with `manylights
capture CAPTURE.json -o DIR/capture/<capture> [--set ...]`; its scene must have media and a reference
<stem>.full.exr (tests/reference/, see its README), its frames the scene's camera, the reference size, outputs exr
and stats and the layers listed in LAYERS. What each frame is comes from its stats file's settings (the values it
rendered with): b = vpl_gather.bound, the compensation's iterations and transmittance:
    unclamped     b = inf
    clamped       b finite, media_compensation.iterations = 0 (or media_vpl.enabled = false)
    compensated   b finite, iterations > 0

Per frame, our `combined` against the reference `full` (Mitsuba volpath, all orders, surfaces and medium), over the
whole image and over the medium's pixels ("plume": our T_cam, the `transmittance` layer, below 0.999, as
scripts/report_media.py; mltools.media):
    energy          sum(ours) / sum(ref)
    relMSE          mean((ours - ref)^2 / (ref^2 + 0.01))                                (scripts/metrics.py)
    block relMSE    the relMSE of the 4x4-block means (over the plume: the blocks holding a plume pixel)
    HDR-FLIP        mean HDR-FLIP (over the plume: the whole image's FLIP map averaged there)
and the sums over the image of the media layers (media_single, media_multiple, media_residual, media_compensation;
R + G + B) and of the surfaces' clamped-away `residual` (T_cam x residual: ssbc is off in this scene, so what the
bound removes on the surfaces is not compensated; the diagnostics table adds it back to tell the medium's error from
the surfaces').

Goals (PASS / MISS):
    energy      every compensated frame's plume energy within 5 % of the reference
    relMSE      every compensated frame's plume relMSE at most half of the clamped frame's with the same b (the same
                goal on the block relMSE is printed too, for information)
Check: media_multiple(b) + media_residual(b) against media_multiple(inf) for every finite b (the frames' jitter is
seeded alike, so only float rounding should differ): the largest per-pixel difference and the relative difference
of the sums; and T_cam, media_single (independent of b and the compensation) and media_multiple (independent of the
compensation) must be the same in the frames, bit for bit where they should be; the report warns where not.

Scan-line plot (DIR/scanline.png): the luminance (Rec. 709) of `combined` along one image row through the plume (by
default the row showing the world height --height, 1.0 m, at the camera target's x, z): clamped, unclamped and
compensated (b = --scan-bound, 4) and the reference; below, ours / reference of the 4x4-block means along the block
row holding that row; the plume's columns on that row shaded.

DIR gets report.md (the tables also on stdout), results.csv (one row per frame), consistency.csv, scanline.png,
strips/ (per frame: ours | reference | HDR-FLIP | (ours - ref) / (ref + 0.05), and the media layers of each frame)
and capture/<capture>/ (capture.json, timings.csv, stats; the EXRs only with --keep-exr), written through a
temporary folder next to DIR.

Exit status: 0 success (also when a goal is missed: the report says so), 1 runtime failure, 2 bad input.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from mltools.bootstrap import require
require(__name__, "numpy", "OpenEXR", "flip_evaluator", "matplotlib", "PIL")

import numpy as np  # noqa: E402

import metrics  # noqa: E402
from mltools import DEFAULT_EXE, ROOT  # noqa: E402
from mltools.errors import BadInput, Failure, run_guarded  # noqa: E402
from mltools.folders import replace_folder  # noqa: E402
from mltools.images import colours, ratio_axis, safe_name, save_png, strip, to_display  # noqa: E402
from mltools.inputs import load_json  # noqa: E402
from mltools.media import BLOCK, MEDIUM_T, check_media_capture, errors, medium_mask, scan_row  # noqa: E402
from mltools.runner import capture, check_exe, script_command  # noqa: E402
from mltools.tables import fmt, markdown_table, text_table, write_csv  # noqa: E402

DEFAULT_CAPTURE = ROOT / "scenes" / "captures" / "report_smoke_multiple.json"
LAYERS = ("combined", "transmittance", "residual", "media_single", "media_multiple", "media_residual",
          "media_compensation")
MEDIA_LAYERS = ("media_single", "media_multiple", "media_residual", "media_compensation")
GOAL_ENERGY = 0.05        # compensated: plume energy within 5 % of the reference
GOAL_RELMSE_FACTOR = 0.5  # compensated: plume relMSE at most half of the clamped one (same b)
DIFF_RANGE = 0.25         # strips: signed relative difference shown from -25 % to +25 %
ROUNDING = 1e-5           # bounded + residual = unbounded: largest difference over the largest value, float rounding


# ------------------------------------------------------------------------------------------------------ frames

def frame_config(stats: dict, where: str) -> dict:
    """b, iterations, transmittance and the kind of a frame from its stats file's settings."""
    s = stats.get("settings")
    if not isinstance(s, dict):
        raise Failure(f"{where}: no settings in the stats file")
    try:
        b = s["vpl_gather.bound"]
        bound = math.inf if b == "inf" else float(b)
        iterations = int(s["media_compensation.iterations"])
        transmittance = str(s["media_compensation.transmittance"])
    except (KeyError, TypeError, ValueError) as e:
        raise Failure(f"{where}: settings: {e!r} (a renderer without media_compensation?)") from None
    enabled = bool(s.get("media_vpl.enabled", True))
    kind = "unclamped" if math.isinf(bound) else "compensated" if iterations > 0 and enabled else "clamped"
    if not enabled:
        kind += " (no media VPLs)"
    return {"bound": bound, "iterations": iterations if kind == "compensated" else 0,
            "rendered_iterations": iterations, "transmittance": transmittance, "kind": kind,
            "media_vpl_enabled": enabled}


def bound_text(b: float) -> str:
    return "inf" if math.isinf(b) else f"{b:g}"


def label(cfg: dict) -> str:
    text = f"{cfg['kind']} b={bound_text(cfg['bound'])}"
    if cfg["kind"] == "compensated":
        text += f" it={cfg['iterations']} {cfg['transmittance']}"
    return text


def same_as(images: dict, names, layer: str):
    """For each frame, the first frame before it whose `layer` is identical, bit for bit (None when none)."""
    seen, out = {}, {}
    for n in names:
        key = images[n][layer].tobytes()
        out[n] = seen.get(key)
        seen.setdefault(key, n)
    return out


# ---------------------------------------------------------------------------------------------------- checks

def consistency(frames, images):
    """bounded + residual against unbounded for every finite b (the first frame of each b), and the layers that must
    not depend on b or the compensation. Returns (rows, warnings)."""
    unb = [f for f in frames if f["cfg"]["kind"] == "unclamped"]
    rows, warnings = [], []
    if not unb:
        warnings.append("no unclamped frame (b = inf): the bounded + residual = unbounded check is skipped")
    else:
        u = images[unb[0]["name"]]
        mm_inf = u["media_multiple"]
        if float(np.abs(u["media_residual"]).max()) > 0:
            warnings.append(f"`{unb[0]['name']}` (b = inf) has a media_residual layer that is not zero (largest "
                            f"{float(np.abs(u['media_residual']).max()):.3g})")
        done = set()
        for f in frames:
            b = f["cfg"]["bound"]
            if math.isinf(b) or b in done or not f["cfg"]["media_vpl_enabled"]:
                continue
            done.add(b)
            L = images[f["name"]]
            total = L["media_multiple"] + L["media_residual"]
            d = np.abs(total - mm_inf)
            s_inf = float(mm_inf.sum())
            rel = (float(total.sum()) - s_inf) / s_inf if s_inf else float("nan")
            scale = float(np.abs(mm_inf).max())
            r = {"bound": b, "frame": f["name"], "unbounded_frame": unb[0]["name"],
                 "max_abs_diff": float(d.max()), "max_unbounded": scale,
                 "max_abs_diff_relative": float(d.max()) / scale if scale else float("nan"),
                 "sum_bounded": float(L["media_multiple"].sum()), "sum_residual": float(L["media_residual"].sum()),
                 "sum_unbounded": s_inf, "sum_relative_diff": rel, "pixels_above_rounding":
                 int((d.max(-1) > ROUNDING * max(scale, 1e-30)).sum())}
            r["verdict"] = "float rounding" if r["max_abs_diff"] <= ROUNDING * scale else "DIFFERS"
            rows.append(r)
    names = [f["name"] for f in frames]
    first = names[0]
    for layer in ("transmittance", "media_single"):
        for n in names[1:]:
            d = float(np.abs(images[n][layer] - images[first][layer]).max())
            if d > 0:
                warnings.append(f"`{n}`: {layer} differs from `{first}`'s by up to {d:.3g}, though neither the bound "
                                "nor the compensation should change it")
    for b in {f["cfg"]["bound"] for f in frames}:
        group = [f["name"] for f in frames if f["cfg"]["bound"] == b and f["cfg"]["media_vpl_enabled"]]
        for n in group[1:]:
            d = float(np.abs(images[n]["media_multiple"] - images[group[0]]["media_multiple"]).max())
            if d > 0:
                warnings.append(f"`{n}`: media_multiple differs from `{group[0]}`'s (the same b = {bound_text(b)}) by "
                                f"up to {d:.3g}: the compensation should not change it")
    for f in frames:
        if f["cfg"]["kind"] != "compensated":
            mc = float(np.abs(images[f["name"]]["media_compensation"]).max())
            if mc > 0:
                warnings.append(f"`{f['name']}` ({f['cfg']['kind']}) has media_compensation up to {mc:.3g}")
        for layer in LAYERS:
            bad = int((~np.isfinite(images[f["name"]][layer])).sum())
            if bad:
                warnings.append(f"`{f['name']}`: {bad} values of layer {layer} are NaN or infinite")
            neg = float(images[f["name"]][layer].min())
            if neg < 0:
                warnings.append(f"`{f['name']}`: layer {layer} has negative values (down to {neg:.3g})")
    return rows, warnings


def goals(frames):
    """Each compensated frame's goals: (energy verdict, relMSE verdict, block relMSE verdict, the clamped frame)."""
    clamped = {}
    for f in frames:
        if f["cfg"]["kind"] == "clamped":
            clamped.setdefault(f["cfg"]["bound"], f)
    for f in frames:
        if f["cfg"]["kind"] != "compensated":
            f["goal_energy"] = f["goal_relmse"] = f["goal_block"] = None
            f["clamped"] = None
            continue
        m = f["metrics"]
        f["goal_energy"] = abs(m["medium_energy"] - 1) <= GOAL_ENERGY
        c = clamped.get(f["cfg"]["bound"])
        f["clamped"] = c["name"] if c else None
        if c is None:
            f["goal_relmse"] = f["goal_block"] = None
            f["relmse_over_clamped"] = f["block_over_clamped"] = float("nan")
        else:
            f["relmse_over_clamped"] = m["medium_relmse"] / c["metrics"]["medium_relmse"]
            f["block_over_clamped"] = m["medium_block_relmse"] / c["metrics"]["medium_block_relmse"]
            f["goal_relmse"] = f["relmse_over_clamped"] <= GOAL_RELMSE_FACTOR
            f["goal_block"] = f["block_over_clamped"] <= GOAL_RELMSE_FACTOR


def verdict(v):
    return "–" if v is None else "PASS" if v else "MISS"


# ------------------------------------------------------------------------------------------------------ plot

def plot_scanline(path: Path, row: int, note: str, ref, curves, mask_row):
    """Top: the luminance of image row `row` of the reference and of each curve (label, HxWx3 image); the plume's
    columns (mask_row) shaded. Bottom: ours / reference of the 4x4-block means' luminance along the block row that
    holds `row`, where the reference is above 2 % of its largest block there."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    lum = metrics.luminance
    x = np.arange(ref.shape[1])
    ref_band = lum(metrics.block_mean(ref, BLOCK))[row // BLOCK]
    xb = (np.arange(len(ref_band)) + 0.5) * BLOCK - 0.5
    lit = ref_band > 0.02 * ref_band.max()
    ratios = [lum(metrics.block_mean(img, BLOCK))[row // BLOCK][lit] / ref_band[lit] for _, _, img in curves]
    lo = min([0.7] + [float(r.min()) for r in ratios])
    hi = max([1.3] + [float(r.max()) for r in ratios])
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 7.5), sharex=True, constrained_layout=True,
                               gridspec_kw={"height_ratios": [3, 2]})
    for ax in (a, b):
        for c in np.flatnonzero(mask_row):
            ax.axvspan(c - 0.5, c + 0.5, color="0.92", lw=0)
    a.plot(x, lum(ref)[row], color="black", lw=2.4, label="reference full (Mitsuba volpath, all orders)")
    styles = {"clamped": ("tab:blue", "--"), "unclamped": ("tab:red", "-."), "compensated": ("tab:green", "-")}
    for name, kind, img in curves:
        colour, ls = styles.get(kind, ("tab:grey", ":"))
        a.plot(x, lum(img)[row], color=colour, lw=1.2, ls=ls, alpha=0.9, label=f"ours: {name}")
        band = lum(metrics.block_mean(img, BLOCK))[row // BLOCK]
        b.plot(xb[lit], band[lit] / ref_band[lit], color=colour, lw=1.2, ls=ls, marker="o", ms=3, label=name)
    a.set_ylabel("combined, luminance (Rec. 709)")
    a.set_title(f"row {row} {note}\ngrey: the plume's pixels on this row (T_cam < {MEDIUM_T})", fontsize=10)
    a.legend(fontsize=8, loc="upper left")
    a.grid(alpha=0.3)
    # At most 3: one singular VPL must not squash the rest.
    ratio_axis(b, row, BLOCK, GOAL_ENERGY, (max(lo * 0.95, 0.0), min(hi * 1.05, 3.0)), 8)
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------------------- run

def run(args, argv):
    refs = Path(args.references)
    ref_index = load_json(refs / "references.json", "reference index")
    check_exe(args.exe)
    cap = check_media_capture(Path(args.capture), refs, ref_index, LAYERS, ("full",))
    return replace_folder(args.output, lambda tmp: build(args, argv, cap, refs, tmp))


def build(args, argv, cap, refs: Path, tmp: Path):
    (tmp / "strips").mkdir()
    cdir = tmp / "capture" / cap["path"].stem
    cdir.parent.mkdir()
    extra = [a for kv in args.set for a in ("--set", kv)]
    summary = capture(args.exe, cap["path"], cdir, f"manylights capture {cap['path']}", extra=extra)
    gl = summary.get("gl", {})
    ref = metrics.read_exr_layer(refs / f"{cap['stem']}.full.exr", "full").astype(np.float64)
    h = ref.shape[0]
    row = args.row if args.row is not None else scan_row(cap["scene"]["camera"], h, args.height)
    if not 0 <= row < h:
        raise BadInput(f"--row {row} is outside the image (0 .. {h - 1})")
    frames, images = [], {}
    for fr in summary["frames"]:
        name = fr["frame"]
        stats = load_json(cdir / fr["files"]["stats"], "stats file")
        cfg = frame_config(stats, str(cdir / fr["files"]["stats"]))
        exr = cdir / fr["files"]["exr"]
        try:
            L = {l: metrics.read_exr_layer(exr, l)[..., :3].astype(np.float64) for l in LAYERS}
        except (OSError, KeyError) as e:
            raise Failure(f"{exr}: {e}") from None
        if L["combined"].shape != ref.shape:
            raise BadInput(f"{cap['path']}: frame {name}: {L['combined'].shape[1]}x{L['combined'].shape[0]} differs "
                           f"from the reference {ref.shape[1]}x{ref.shape[0]}")
        images[name] = L
        mask = medium_mask(L["transmittance"])
        m, flip_map = errors(L["combined"], ref, mask)
        surf = L["combined"] + L["transmittance"] * L["residual"]   # the surfaces' clamped-away light added back
        ms, _ = errors(surf, ref, mask)
        sums = {l: float(L[l].sum()) for l in MEDIA_LAYERS}
        sums["surface_residual"] = float((L["transmittance"] * L["residual"]).sum())
        sums["surface_residual_plume"] = float((L["transmittance"] * L["residual"])[mask].sum())
        frames.append({"name": name, "cfg": cfg, "label": label(cfg), "metrics": m, "surface_unclamped": ms,
                       "sums": sums, "gpu_total_ms": fr["gpu_total_ms"], "gpu_ms": fr["gpu_ms"]})
        diff = (L["combined"] - ref).mean(-1) / (ref.mean(-1) + 0.05)
        sname = safe_name(name) + ".png"
        save_png(tmp / "strips" / sname, strip([to_display(L["combined"]), to_display(ref),
                                                colours(flip_map, "magma", 0, 1),
                                                colours(diff, "coolwarm", -DIFF_RANGE, DIFF_RANGE)]))
        frames[-1]["strip"] = sname
    if not frames:
        raise Failure(f"{cdir / 'capture.json'}: no frames")
    # The media layers of every frame on one exposure: the largest 99.5th percentile of media_single's.
    expo = 0.8 / max(float(np.percentile(images[f["name"]]["media_single"], 99.5)) for f in frames)
    for f in frames:
        sname = "media_" + safe_name(f["name"]) + ".png"
        save_png(tmp / "strips" / sname, strip([to_display(images[f["name"]][l] * expo) for l in MEDIA_LAYERS]))
        f["media_strip"] = sname
    cons, warnings = consistency(frames, images)
    goals(frames)
    for n, s in same_as(images, [f["name"] for f in frames], "combined").items():
        if s:
            warnings.append(f"`{n}` gives the same combined picture as `{s}` (bit for bit)")

    # Scan line: clamped, unclamped and compensated at --scan-bound, and the reference.
    curves = []
    for kind in ("clamped", "unclamped", "compensated"):
        pick = [f for f in frames if f["cfg"]["kind"] == kind and (kind == "unclamped" or f["cfg"]["bound"] ==
                                                                   args.scan_bound)]
        if kind == "compensated":
            pick = [f for f in pick if f["cfg"]["transmittance"] == "march"] or pick
        if pick:
            curves.append((pick[0]["label"], kind, images[pick[0]["name"]]["combined"]))
        else:
            warnings.append(f"scan line: no {kind} frame" + ("" if kind == "unclamped" else
                                                           f" with b = {args.scan_bound:g}"))
    note = (f"of {h} (the world height {args.height} m at the camera target's x, z)" if args.row is None
            else f"of {h}")
    plot_scanline(tmp / "scanline.png", row, f"{note}, {cap['stem']}", ref, curves,
                  medium_mask(images[frames[0]["name"]]["transmittance"])[row])
    scan = {"row": row, "note": note, "curves": [c[0] for c in curves]}

    if not args.keep_exr:
        for f in cdir.glob("*.exr"):
            f.unlink()
    tables_ = make_tables(frames, cons)
    for title, header, body in tables_:
        print(f"\n{title}\n")
        print(text_table(header, body))
    print("\nGoals: " + goal_summary(frames))
    for w in warnings:
        print("warning: " + w.replace("`", ""), file=sys.stderr)
    write_results(frames, cons, tmp)
    write_markdown(args, argv, cap, frames, tables_, scan, gl, warnings, tmp / "report.md")


# ------------------------------------------------------------------------------------------------------ output

def e(v):
    return fmt(v, kind="e")


def f4(v):
    return fmt(v, 4)


def make_tables(frames, cons):
    """(title, header, body) of every table: errors, goals, diagnostics, layer sums, consistency."""
    out = []
    out.append(("Combined against the reference `full`: whole image | plume",
                ["frame", "configuration", "energy", "relMSE", f"{BLOCK}x{BLOCK} relMSE", "HDR-FLIP",
                 "plume energy", "plume relMSE", f"plume {BLOCK}x{BLOCK} relMSE", "plume HDR-FLIP"],
                [[f["name"], f["label"], f4(m["energy"]), e(m["relmse"]), e(m["block_relmse"]), f4(m["flip_hdr"]),
                  f4(m["medium_energy"]), e(m["medium_relmse"]), e(m["medium_block_relmse"]),
                  f4(m["medium_flip_hdr"])] for f in frames for m in [f["metrics"]]]))
    comp = [f for f in frames if f["cfg"]["kind"] == "compensated"]
    out.append(("Goals (compensated frames)",
                ["frame", f"plume energy (|−1| ≤ {GOAL_ENERGY:.0%})", "energy goal", "clamped frame (same b)",
                 "plume relMSE / clamped's", f"relMSE goal (≤ {GOAL_RELMSE_FACTOR:g})",
                 f"plume {BLOCK}x{BLOCK} relMSE / clamped's", "(block, for information)"],
                [[f["name"], f4(f["metrics"]["medium_energy"]), verdict(f["goal_energy"]), f["clamped"] or "–",
                  f4(f["relmse_over_clamped"]), verdict(f["goal_relmse"]), f4(f["block_over_clamped"]),
                  verdict(f["goal_block"])] for f in comp]))
    out.append(("Diagnostics: the surfaces' clamped-away light added back (combined + T_cam × residual)",
                ["frame", "T_cam × residual sum", "in the plume", "energy", "plume energy", "plume relMSE",
                 f"plume {BLOCK}x{BLOCK} relMSE"],
                [[f["name"], f4(f["sums"]["surface_residual"]), f4(f["sums"]["surface_residual_plume"]),
                  f4(m["energy"]), f4(m["medium_energy"]), e(m["medium_relmse"]), e(m["medium_block_relmse"])]
                 for f in frames for m in [f["surface_unclamped"]]]))
    out.append(("Media layers: sums over the image (R + G + B)",
                ["frame"] + list(MEDIA_LAYERS) + ["multiple + residual", "compensation / residual",
                                                  "multiple + compensation"],
                [[f["name"]] + [f4(s[l]) for l in MEDIA_LAYERS]
                 + [f4(s["media_multiple"] + s["media_residual"]),
                    f4(s["media_compensation"] / s["media_residual"]) if s["media_residual"] > 0 else "–",
                    f4(s["media_multiple"] + s["media_compensation"])]
                 for f in frames for s in [f["sums"]]]))
    out.append(("Check: media_multiple(b) + media_residual(b) = media_multiple(inf)",
                ["b", "frame", "vs", "max |diff| per pixel", "largest unbounded value", "max |diff| / largest",
                 "sum b + residual", "sum inf", "relative sum diff", "verdict"],
                [[bound_text(r["bound"]), r["frame"], r["unbounded_frame"], e(r["max_abs_diff"]),
                  e(r["max_unbounded"]), e(r["max_abs_diff_relative"]), f4(r["sum_bounded"] + r["sum_residual"]),
                  f4(r["sum_unbounded"]), e(r["sum_relative_diff"]), r["verdict"]] for r in cons]))
    return out


def goal_summary(frames):
    comp = [f for f in frames if f["cfg"]["kind"] == "compensated"]
    parts = []
    for key, what in (("goal_energy", f"plume energy within {GOAL_ENERGY:.0%}"),
                      ("goal_relmse", f"plume relMSE ≤ {GOAL_RELMSE_FACTOR:g} × clamped")):
        vs = [f[key] for f in comp if f[key] is not None]
        parts.append(f"{what}: {sum(vs)}/{len(vs)} PASS" + (" (MISS: " + ", ".join(
            f["name"] for f in comp if f[key] is False) + ")" if not all(vs) else ""))
    return "; ".join(parts)


def write_results(frames, cons, tmp: Path):
    mkeys = ["energy", "relmse", "block_relmse", "flip_hdr", "medium_pixels", "medium_energy", "medium_relmse",
             "medium_block_relmse", "medium_flip_hdr"]
    skeys = list(MEDIA_LAYERS) + ["surface_residual", "surface_residual_plume"]

    def num(v):
        return None if v is None or (isinstance(v, float) and (math.isnan(v) or math.isinf(v))) else v

    def goal(v):
        return None if v is None else int(v)
    write_csv(tmp / "results.csv",
              ["frame", "kind", "bound", "iterations", "transmittance", "gpu_total_ms"] + mkeys
              + [f"surface_unclamped_{k}" for k in mkeys[5:]] + [f"sum_{k}" for k in skeys]
              + ["clamped_frame", "relmse_over_clamped", "block_relmse_over_clamped", "goal_energy", "goal_relmse"],
              [[f["name"], f["cfg"]["kind"], bound_text(f["cfg"]["bound"]), f["cfg"]["iterations"],
                f["cfg"]["transmittance"], f["gpu_total_ms"]] + [num(f["metrics"][k]) for k in mkeys]
               + [num(f["surface_unclamped"][k]) for k in mkeys[5:]] + [f["sums"][k] for k in skeys]
               + [f["clamped"] or "", num(f.get("relmse_over_clamped")), num(f.get("block_over_clamped")),
                  goal(f["goal_energy"]), goal(f["goal_relmse"])] for f in frames])
    ckeys = ["frame", "unbounded_frame", "max_abs_diff", "max_unbounded", "max_abs_diff_relative", "sum_bounded",
             "sum_residual", "sum_unbounded", "sum_relative_diff", "pixels_above_rounding", "verdict"]
    write_csv(tmp / "consistency.csv", ["bound"] + ckeys, [[bound_text(r["bound"])] + [r[k] for k in ckeys]
                                                           for r in cons])


def write_markdown(args, argv, cap, frames, tables_, scan, gl, warnings, path: Path):
    i = cap["info"]
    nf, nb = i.get("noise_floor_relmse", {}), i.get("noise_floor_block4_relmse", {})
    L = ["# Multiple scattering and bias compensation in the medium against the Mitsuba reference\n",
         "Made with one command, from the repository root:\n",
         f"```sh\n{script_command('report_media_multiple.py', argv)}\n```\n", "## How the numbers were made\n",
         f"- **Renderer**: GL `{gl.get('renderer', '?')}` (`{gl.get('platform', '?')}`)."
         + (f" Settings given to every frame: `{' '.join(args.set)}`." if args.set else ""),
         f"- **Reference** `{cap['stem']}` `full`: Mitsuba {i.get('mitsuba')} `{i.get('variant')}`, "
         f"`{i.get('integrator', 'path')}` all orders, {i.get('spp')} spp, {i.get('size')}; its noise floor (relMSE "
         f"against the converged image) {nf.get('full', float('nan')):.1e}, 4x4-block "
         f"{nb.get('full', float('nan')):.1e}.",
         "- **Frames** (`capture/`): what each is comes from the settings it rendered with (stats file): "
         "unclamped b = inf; clamped: b finite, `media_compensation.iterations` = 0; compensated: iterations > 0. "
         "b = `vpl_gather.bound` clamps the surfaces' VPL gather too, and `ssbc.iterations` is 0 in this scene: "
         "what the bound removes on the surfaces is not compensated in any frame (the diagnostics table adds it back).",
         f"- **Metrics**: our `combined` against the reference `full`; the **plume** is the pixels whose T_cam (our "
         f"`transmittance`, mean of R, G, B) is below {MEDIUM_T} ({frames[0]['metrics']['medium_pixels']} of "
         f"{i.get('size')} here). energy = sum(ours) / sum(ref); relMSE = mean((ours − ref)² / (ref² + "
         f"{metrics.RELMSE_EPSILON})); {BLOCK}x{BLOCK} relMSE = the same on the {BLOCK}×{BLOCK}-block means (over the "
         "plume: the blocks holding a plume pixel); HDR-FLIP = mean HDR-FLIP (over the plume: the whole image's FLIP "
         "map averaged there).",
         f"- **Goals**: every compensated frame's plume energy within {GOAL_ENERGY:.0%} of the reference; its plume "
         f"relMSE at most {GOAL_RELMSE_FACTOR:g} × the clamped frame's with the same b (the block relMSE ratio is "
         "shown beside it, for information: the pixel relMSE also counts the noise that averages out within 4×4 "
         "pixels, ours and the reference's).",
         f"- **Result**: {goal_summary(frames)}."]
    for w in warnings:
        L.append(f"- **Warning**: {w}.")
    L.append("\n## Results\n")
    for title, header, body in tables_:
        L.append(f"### {title}\n")
        L.append(markdown_table(header, body))
        L.append("")
    L.append(f"\n## Scan line\n\nRow {scan['row']} {scan['note']}: the luminance of `combined` of "
             + ", ".join(f"`{c}`" for c in scan["curves"]) + " and the reference; below, ours / reference of the "
             f"{BLOCK}x{BLOCK}-block means along the block row holding it (dashed: ±{GOAL_ENERGY:.0%}); grey: the "
             "plume's pixels on the row.\n\n![scan line](scanline.png)\n")
    L.append("## Image strips\n\nPer frame: ours (combined) | reference full | HDR-FLIP (magma, 0 – 1) | "
             f"(ours − ref) / (ref + 0.05), blue −{DIFF_RANGE:.0%} … red +{DIFF_RANGE:.0%}; then its media layers "
             f"({', '.join(MEDIA_LAYERS)}), all on one exposure. Linear radiance clamped to [0, 1], sRGB-encoded.\n")
    for f in frames:
        L.append(f"- `{f['name']}` ({f['label']}): ![{f['name']}](strips/{f['strip']}) "
                 f"![{f['name']} media](strips/{f['media_strip']})")
    L.append("")
    path.write_text("\n".join(L))


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description="multiple scattering and bias compensation in the medium: capture, "
                                             "compare combined with the all-orders reference, report (see the "
                                             "script's docstring)")
    ap.add_argument("capture", nargs="?", default=str(DEFAULT_CAPTURE), metavar="CAPTURE.json",
                    help="the capture script (default scenes/captures/report_smoke_multiple.json)")
    ap.add_argument("-o", "--output", required=True, metavar="DIR")
    ap.add_argument("--references", default=str(ROOT / "tests" / "reference"))
    ap.add_argument("--exe", default=str(DEFAULT_EXE))
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a setting for every frame (manylights capture --set), after the script's own")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--row", type=int, help="the scan line's image row (0 = top)")
    g.add_argument("--height", type=float, default=1.0,
                   help="the scan line shows this world height (m) at the camera target's x, z (default 1.0)")
    ap.add_argument("--scan-bound", type=float, default=4.0, metavar="B",
                    help="the b of the clamped and compensated curves of the scan line (default 4)")
    ap.add_argument("--keep-exr", action="store_true", help="keep the capture's EXRs in DIR/capture")
    args = ap.parse_args(argv)
    return run_guarded(run, args, argv, "report.md")


if __name__ == "__main__":
    sys.exit(main())
