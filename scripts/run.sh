#!/usr/bin/env bash
# Sets up (Debian packages as root, CMake + Ninja Release build), renders the default scene headless and prints
# where the EXR and PNG are. Extra arguments go to `manylights render` (e.g. --size 256x256 --gl osmesa).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
build_dir="${BUILD_DIR:-$root/build}"
out_dir="${OUT_DIR:-$root/out}"
mkdir -p "$out_dir"
"$build_dir/app/manylights" render "$root/scenes/cornell_spot.json" \
  -o "$out_dir/cornell_spot.exr" -o "$out_dir/cornell_spot.png" --stats "$out_dir/cornell_spot.stats.json" "$@"
echo "EXR (linear, layers combined/direct/emission/albedo/normal/depth): $out_dir/cornell_spot.exr"
echo "PNG (display-referred through OpenColorIO):                     $out_dir/cornell_spot.png"
echo "Per-pass GPU times and settings:                                $out_dir/cornell_spot.stats.json"
