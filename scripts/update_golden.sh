#!/usr/bin/env bash
# Regenerates the golden references in tests/golden/references/ from the current build (llvmpipe).
# A change to a reference is a reviewed change: look at the images before committing them.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
"$build_dir/app/manylights" golden "$root/tests/golden/suite.json" --update --out "$build_dir/golden-update" "$@"
