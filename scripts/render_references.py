#!/usr/bin/env python3
"""Renders the stored ground-truth references tests/reference/<scene>.<depth>.exr (direct, full, indirect) at the
golden size with scripts/reference.py, plus an independent lower-spp render (another seed) to measure each one's
noise floor, and writes tests/reference/references.json (spp, command, seed, times, noise floors).

    render_references.py [--spp 1024] [--noise-spp 256] [--size 128x128] [--only SCENE ...]

Noise floor: with A at N spp and B at M spp (independent seeds), E[relMSE(A, B)] ~ s2/N + s2/M, so the noise floor
of A (its expected relMSE against the converged image) is relMSE(A, B) * M / (N + M). The same holds for the
4x4-block relMSE (metrics.block_relmse: relMSE of the images averaged over 4x4 pixel blocks), recorded as
noise_floor_block4_relmse.

Scenes with media (cornell_smoke) are rendered with Mitsuba's volpath (reference.py: the grid from `manylights
media-export`, so the renderer must be built); `direct` is then max_depth 2 = direct light on surfaces + single
scattering, both attenuated by the medium.
"""
import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from mltools.bootstrap import require
require(__name__, "numpy", "mitsuba", "drjit", "OpenEXR")   # scripts/reference.py runs with this python

import metrics as M  # noqa: E402
from mltools import ROOT as root  # noqa: E402
from mltools.sizes import size_arg  # noqa: E402

SCENES = ["cornell_spot", "gltf_suzanne", "gltf_emissive_strength", "gltf_cornell_original", "gltf_cornell_suzanne",
          "cornell_smoke", "gltf_cornell_original_emitter", "gltf_cornell_suzanne_emitter",
          "cornell_spot_corner"]


def size_text(text):
    """--size checked as reference.py will read it, kept as written (it goes into references.json)."""
    size_arg(text)
    return text


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--spp", type=int, default=1024)
    ap.add_argument("--noise-spp", type=int, default=256)
    ap.add_argument("--size", type=size_text, default="128x128")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--out", type=Path, default=root / "tests" / "reference")
    ap.add_argument("--scratch", type=Path, default=Path("/tmp/manylights-reference-noise"))
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    a.scratch.mkdir(parents=True, exist_ok=True)
    index_file = a.out / "references.json"
    index = json.loads(index_file.read_text()) if index_file.exists() else {}
    for scene in a.only or SCENES:
        src = root / "scenes" / f"{scene}.json"
        cmd = [sys.executable, str(root / "scripts" / "reference.py"), str(src.relative_to(root)), "-o",
               str((a.out / scene).relative_to(root)), "--size", a.size, "--spp", str(a.spp), "--depth",
               "direct,full", "--seed", str(a.seed), "--exr-layers", "named", "--quiet"]
        t0 = time.time()
        subprocess.run(cmd, check=True, cwd=root)
        wall = time.time() - t0
        ncmd = [sys.executable, str(root / "scripts" / "reference.py"), str(src), "-o", str(a.scratch / scene),
                "--size", a.size, "--spp", str(a.noise_spp), "--depth", "direct,full", "--seed",
                str(a.seed + 1000), "--exr-layers", "named", "--quiet"]
        subprocess.run(ncmd, check=True, cwd=root)
        meta = json.loads((a.out / f"{scene}.json").read_text())
        entry = {"spp": a.spp, "seed": a.seed, "size": a.size, "command": " ".join(["scripts/reference.py"] + cmd[2:]),
                 "wall_time_s": round(wall, 1), "mitsuba": meta["mitsuba_version"], "variant": meta["variant"],
                 "noise_spp": a.noise_spp, "noise_floor_relmse": {}, "rmse_noise": {},
                 "noise_floor_block4_relmse": {}}
        if "integrator" in meta:
            entry["integrator"] = meta["integrator"]
        if meta.get("media"):
            entry["media"] = [{k: m[k] for k in ("name", "size", "sigma_t_scale", "albedo", "g", "max_density")}
                              for m in meta["media"]]
        for depth in ("direct", "full", "indirect"):
            ref = M.read_exr_layer(a.out / f"{scene}.{depth}.exr", depth)
            other = M.read_exr_layer(a.scratch / f"{scene}.{depth}.exr", depth)
            k = a.noise_spp / (a.spp + a.noise_spp)
            entry["noise_floor_relmse"][depth] = M.relmse(other, ref) * k
            entry["rmse_noise"][depth] = M.rmse(other, ref) * k ** 0.5
            entry["noise_floor_block4_relmse"][depth] = M.block_relmse(other, ref, 4) * k
        (a.out / f"{scene}.json").unlink()  # the per-render record is folded into references.json
        index[scene] = entry
        index_file.write_text(json.dumps(index, indent=2) + "\n")
        print(f"{scene}: {wall:.0f} s, noise floor relMSE {entry['noise_floor_relmse']}", flush=True)


if __name__ == "__main__":
    main()
