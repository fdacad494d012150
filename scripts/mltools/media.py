"""What the media reports and benchmarks share: which pixels see the medium, the scan line through it, and the error
of a picture against a reference over the whole image and over the medium's pixels.

    MEDIUM_T                      pixels whose T_cam (our `transmittance` layer, mean of R, G, B) is below this see
                                  the medium ("medium pixels", "the plume")
    medium_mask(t_cam)            HxWx3 (or HxW) T_cam -> HxW bool, T_cam < MEDIUM_T
    scan_row(camera, h, height)   the image row showing world height `height` at the camera target's (x, z)
    check_media_capture(...)      a media report's capture script checked against its scene and references
    errors(ours, ref, mask)       ({energy, relmse, block_relmse, flip_hdr and each over the mask: medium_...},
                                  the HDR-FLIP map)

numpy and metrics (scripts/metrics.py) are imported inside the functions (mltools imports only the standard library
at import time).
"""
from __future__ import annotations

import math
from pathlib import Path

from .errors import BadInput
from .inputs import load_json

MEDIUM_T = 0.999      # pixels whose T_cam is below this see the medium
BLOCK = 4             # the block relMSE's block side (pixels)


def medium_mask(t_cam):
    """HxW bool: the pixels whose T_cam (mean of the channels) is below MEDIUM_T."""
    import numpy as np
    t = np.asarray(t_cam, np.float64)
    return (t.mean(-1) if t.ndim == 3 else t) < MEDIUM_T


def scan_row(camera: dict, h: int, height: float) -> int:
    """The image row (0 = top) whose centre is nearest to where world height `height` at the camera target's (x, z)
    projects (pinhole, vertical field of view)."""
    import numpy as np
    pos = np.asarray(camera["position"], np.float64)
    target = np.asarray(camera["target"], np.float64)
    p = np.array([target[0], height, target[2]])
    f = target - pos
    f /= np.linalg.norm(f)
    r = np.cross(f, np.asarray(camera.get("up", [0, 1, 0]), np.float64))
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    v = p - pos
    ndc_y = (v @ u) / (v @ f) / math.tan(math.radians(camera["fov_y_deg"]) / 2)
    return int(np.clip(math.floor((1 - ndc_y) / 2 * h), 0, h - 1))


def errors(ours, ref, mask, block: int = BLOCK):
    """The error of ours against ref (HxWx3 linear radiance) over the whole image and over mask (HxW bool, the
    medium's pixels): energy = sum(ours) / sum(ref), relMSE, the block x block-block relMSE (over the mask: the blocks
    holding at least one masked pixel) and mean HDR-FLIP (over the mask: the mean of the whole image's FLIP map
    there). Returns (dict, FLIP map); the medium_ values are NaN when the mask is empty."""
    import numpy as np
    import metrics
    flip, flip_map = metrics.flip_eval(ours, ref, hdr=True)
    out = {"energy": metrics.energy_ratio(ours, ref), "relmse": metrics.relmse(ours, ref),
           "block_relmse": metrics.block_relmse(ours, ref, block), "flip_hdr": flip}
    nan = float("nan")
    any_ = bool(np.asarray(mask).any())
    out["medium_pixels"] = int(np.asarray(mask).sum())
    out["medium_energy"] = metrics.energy_ratio(ours, ref, mask) if any_ else nan
    out["medium_relmse"] = metrics.relmse(ours, ref, mask) if any_ else nan
    out["medium_block_relmse"] = metrics.block_relmse(ours, ref, block, mask=mask) if any_ else nan
    out["medium_flip_hdr"] = float(flip_map[np.asarray(mask, bool)].mean()) if any_ else nan
    return out, flip_map


def check_media_capture(path: Path, refs: Path, ref_index: dict, layers, depths) -> dict:
    """A capture script a media report renders, checked: its scene has media and references <stem>.<depth>.exr
    (every depth) with an entry in references.json (ref_index); every frame uses the scene's camera and the
    reference size and writes exr and stats with every layer in `layers`. BadInput names the file and field.
    Returns {path, scene_file, scene, stem, info (the reference index entry), timing}."""
    cap = load_json(path, "capture script")
    if not isinstance(cap, dict) or not isinstance(cap.get("scene"), str):
        raise BadInput(f"{path}: /scene: expected the scene file name")
    scene_file = (path.parent / cap["scene"]).resolve()
    if not scene_file.is_file():
        raise BadInput(f"{path}: /scene: scene file not found: {scene_file}")
    scene = load_json(scene_file, "scene")
    if not scene.get("media"):
        raise BadInput(f"{path}: scene {scene_file.name} has no media (use scripts/report.py)")
    stem = scene_file.stem
    for depth in depths:
        if not (refs / f"{stem}.{depth}.exr").is_file():
            raise BadInput(f"{path}: no reference for scene {stem}: {refs / f'{stem}.{depth}.exr'} not found")
    info = ref_index.get(stem)
    if info is None:
        raise BadInput(f"{refs / 'references.json'}: no entry for scene {stem}")
    ref_size = [int(v) for v in str(info.get("size", "")).split("x")]
    frames = cap.get("frames")
    if not isinstance(frames, list) or not frames:
        raise BadInput(f"{path}: /frames: a capture needs at least one frame")
    size = (cap.get("settings") or {}).get("render.size")
    for i, fr in enumerate(frames):
        where = f"{path}: /frames/{i}"
        if not isinstance(fr, dict):
            raise BadInput(f"{where}: expected an object")
        if "camera" in fr:
            raise BadInput(f"{where}: the report needs the scene's default camera (the reference's); remove 'camera'")
        fo, fl = fr.get("outputs", cap.get("outputs", [])), fr.get("layers", cap.get("layers", []))
        for o in ("exr", "stats"):
            if o not in fo:
                raise BadInput(f"{where}: the report needs output '{o}' (outputs: {fo})")
        missing = [l for l in layers if l not in fl]
        if missing:
            raise BadInput(f"{where}: the report needs layers {', '.join(missing)} (layers: {fl})")
        fsize = (fr.get("settings") or {}).get("render.size", size)
        if fsize is not None and list(fsize) != ref_size:
            raise BadInput(f"{where}: render.size {fsize} differs from the reference size {info['size']}")
    if "render.size" in (cap.get("sweep") or {}):
        raise BadInput(f"{path}: /sweep/render.size: the report needs the reference size {info['size']}")
    return {"path": path, "scene_file": scene_file, "scene": scene, "stem": stem, "info": info,
            "timing": cap.get("timing") or {}}
