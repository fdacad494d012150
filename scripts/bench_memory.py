#!/usr/bin/env python3
"""Memory against scene size: generated scenes of N triangles loaded and rendered, with the peak resident memory.

    python3 scripts/bench_memory.py -o DIR [--exe build/app/manylights] [--triangles 500000,1000000,...]
                                    [--size 256x256] [--max-rss-gib G] [--set pass.key=value ...]

Each scene is a room (scenes/cornell_spot.json's walls and spot light) holding a `scatter` of icospheres
(subdivisions 5: 20,480 triangles each) whose count gives N triangles. One `manylights render` per scene at --size
(default 256x256; 64 VPLs with imperfect shadow maps and imperfect further-bounce RSMs: the exact hemicube maps and
the triangle bounce RSMs rasterise every triangle 5 times per VPL and once per bounce source, 115 s of a 121 s frame
at 5 M triangles, a cost of those methods, not of the scene's memory), timed, with its peak resident set size taken
from the kernel (wait4's ru_maxrss) and the stats JSON's triangle count. Prints a table (triangles, seconds, peak
RSS, bytes per triangle above the smallest scene) and writes DIR/memory.csv. Exit 1 when a render fails or, with
--max-rss-gib, when a peak passes that limit. Standard library only.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from mltools.tables import text_table  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
TRIS_PER_SPHERE = 20 * 4 ** 5


def room_scene(triangles):
    base = json.loads((REPO / "scenes" / "cornell_spot.json").read_text())
    copies = max(1, round(triangles / TRIS_PER_SPHERE))
    base["objects"] = [o for o in base["objects"] if o["type"] == "quad"]
    base["objects"].append({"type": "scatter", "name": "spheres", "material": "white", "shape": "sphere",
                            "count": copies, "subdivisions": 5, "region_min": [-0.8, 0.1, -0.8],
                            "region_max": [0.8, 1.5, 0.8], "size_range": [0.01, 0.05], "seed": 3})
    return base, copies * TRIS_PER_SPHERE


def run_measured(cmd):
    """Runs cmd; returns (exit status, seconds, peak RSS in bytes, stderr)."""
    t0 = time.time()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         env=dict(os.environ, MANYLIGHTS_NO_PROGRESS="1"))
    err = p.stderr.read()
    _, status, usage = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    return p.returncode, time.time() - t0, usage.ru_maxrss * 1024, err


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--out", required=True, type=Path)
    ap.add_argument("--exe", default=str(REPO / "build" / "app" / "manylights"))
    ap.add_argument("--triangles", default="500000,1000000,2000000,5000000",
                    help="comma-separated triangle counts (rounded to whole spheres of 20,480)")
    ap.add_argument("--size", default="256x256")
    ap.add_argument("--max-rss-gib", type=float, help="fail when a render's peak RSS passes this")
    ap.add_argument("--set", action="append", default=[], help="extra pass.key=value for every render")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    rows, failed = [], False
    for n in [int(x) for x in a.triangles.split(",") if x]:
        scene, tris = room_scene(n)
        scene_file = a.out / ("scene_%d.json" % tris)
        scene_file.write_text(json.dumps(scene, indent=1))
        exr, stats = a.out / ("render_%d.exr" % tris), a.out / ("stats_%d.json" % tris)
        cmd = [a.exe, "render", str(scene_file), "-o", str(exr), "--stats", str(stats), "--size", a.size,
               "--set", "vpl_sample.count=64", "--set", "vpl_gather.visibility=ism",
               "--set", "vpl_sample.bounce_visibility=ism"]
        for s in a.set:
            cmd += ["--set", s]
        rc, secs, rss, err = run_measured(cmd)
        loaded = None
        if rc == 0 and stats.exists():
            st = json.loads(stats.read_text())
            loaded = st.get("triangles")
        if exr.exists():
            exr.unlink()
        status = "ok" if rc == 0 else "exit %d: %s" % (rc, (err.strip().splitlines() or ["?"])[-1])
        if rc != 0 or (a.max_rss_gib and rss > a.max_rss_gib * 2 ** 30):
            failed = True
            if rc == 0:
                status = "peak RSS above %.1f GiB" % a.max_rss_gib
        rows.append({"triangles": tris, "loaded_triangles": loaded, "seconds": secs, "peak_rss_mib": rss / 2 ** 20,
                     "status": status})
        print("bench_memory: %d triangles: %.1f s, peak RSS %.0f MiB, %s" % (tris, secs, rss / 2 ** 20, status),
              flush=True)
    base = rows[0]
    body = []
    for r in rows:
        per = ("%.0f" % ((r["peak_rss_mib"] - base["peak_rss_mib"]) * 2 ** 20 / (r["triangles"] - base["triangles"]))
               if r["triangles"] > base["triangles"] else "-")
        body.append([str(r["triangles"]), str(r["loaded_triangles"]), "%.1f" % r["seconds"],
                     "%.0f" % r["peak_rss_mib"], per, r["status"]])
    print(text_table(["triangles", "loaded", "seconds", "peak RSS MiB", "bytes/triangle (marginal)", "status"],
                     body))
    with open(a.out / "memory.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
