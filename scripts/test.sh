#!/usr/bin/env bash
# Sets up exactly as run.sh does, then runs every test: unit (CPU), GPU-vs-CPU, golden images, command line and
# bad input, and the viewer under xvfb-run. CI (.ci/run) calls this with MANYLIGHTS_WERROR=ON.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
export BUILD_DIR="$build_dir"
export MANYLIGHTS_PYTHON="${MANYLIGHTS_PYTHON:-ON}"  # the venv for the refcheck tests (scripts/requirements.txt)
extra="-DMANYLIGHTS_BUILD_TESTS=ON"
[ "${MANYLIGHTS_WERROR:-OFF}" = "ON" ] && extra="$extra -DMANYLIGHTS_WERROR=ON"
[ "${MANYLIGHTS_SANITIZE:-OFF}" = "ON" ] && extra="$extra -DMANYLIGHTS_SANITIZE=ON"
CMAKE_ARGS="${CMAKE_ARGS:-} $extra" "$root/scripts/setup.sh"
cd "$build_dir"
ctest --output-on-failure --timeout 600 -j "$(nproc)" "$@"
