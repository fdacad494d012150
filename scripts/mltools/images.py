"""Small images for the reports: linear radiance to 8-bit sRGB, false colours, PNG files, side-by-side strips.

    to_display(linear)            HxWx3 linear radiance -> HxWx3 uint8 (clamped to [0, 1], sRGB-encoded)
    colours(values, cmap, lo, hi) HxW values -> HxWx3 uint8 through a matplotlib colour map, lo .. hi
    save_png(path, rgb)           HxWx3 uint8 -> PNG (PIL, matplotlib's own dependency)
    strip(images, gap, zoom)      uint8 images side by side with white gaps, each enlarged (nearest)
    safe_name(text)               a file name made of text (letters, digits, - _ .; '=' -> '-', others -> '_')
    ratio_axis(ax, row, block, goal, ylim, fontsize)
                                  the scan-line plots' lower panel: ours / reference of block means, 1 and ±goal

numpy, matplotlib and PIL are imported inside the functions (mltools imports only the standard library at import
time).
"""
from __future__ import annotations

from pathlib import Path


def to_display(linear):
    import numpy as np
    import metrics     # scripts/metrics.py (scripts/ is on the path of every script)
    return (metrics._srgb_encode(np.asarray(linear[..., :3], np.float32)) * 255 + 0.5).astype(np.uint8)


def colours(values, cmap, lo, hi):
    import matplotlib
    import numpy as np
    x = np.clip((np.asarray(values, np.float64) - lo) / (hi - lo), 0, 1)
    return (matplotlib.colormaps[cmap](x)[..., :3] * 255 + 0.5).astype(np.uint8)


def save_png(path: Path, rgb):
    import numpy as np
    from PIL import Image  # matplotlib's own dependency
    Image.fromarray(np.ascontiguousarray(rgb, np.uint8), "RGB").save(str(path), "PNG", optimize=True)


def ratio_axis(ax, row, block, goal, ylim, fontsize):
    """Finishes the lower panel of a scan-line plot (scripts/report_media*.py): ours / reference of the block means
    along the scan line's block row, a line at 1 and dashed ones at 1 ± goal."""
    ax.axhline(1.0, color="black", lw=1)
    for v in (1 - goal, 1 + goal):
        ax.axhline(v, color="grey", lw=0.8, ls="--")
    ax.set_ylim(*ylim)
    ax.set_ylabel(f"ours / reference, {block}x{block}-block means\n(block row {row // block}, rows "
                  f"{row // block * block}–{row // block * block + block - 1})")
    ax.set_xlabel("pixel column")
    ax.legend(fontsize=fontsize, loc="upper left")
    ax.grid(alpha=0.3)


def strip(images, gap=2, zoom=2):
    """Images side by side with white gaps, each enlarged zoom times (nearest: the pixels stay visible)."""
    import numpy as np
    images = [np.repeat(np.repeat(im, zoom, 0), zoom, 1) for im in images]
    h, w = images[0].shape[:2]
    out = np.full((h, len(images) * w + (len(images) - 1) * gap, 3), 255, np.uint8)
    for j, im in enumerate(images):
        out[:, j * (w + gap):j * (w + gap) + w] = im
    return out


def safe_name(s: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in s.replace("=", "-"))
