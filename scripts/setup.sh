#!/usr/bin/env bash
# Installs what is missing (Debian packages, as root), then configures and builds manylights.
# Used by run.sh, test.sh and .ci/run so that there is exactly one install list: scripts/deps-debian.txt.
#   BUILD_DIR   build folder (default: build)
#   BUILD_TYPE  CMake build type (default: Release)
#   CMAKE_ARGS  extra CMake arguments (for example -DMANYLIGHTS_SANITIZE=ON)
#   BUILD_TARGETS  space-separated targets to build (default: all); CI's sanitizer stage builds only the tests
#   MANYLIGHTS_PYTHON=ON  also create the Python venv "$BUILD_DIR/venv" with the pinned scripts/requirements.txt
#               (Mitsuba 3, numpy, OpenEXR, flip-evaluator, matplotlib) for scripts/reference.py, scripts/metrics.py
#               and the refcheck tests; scripts/test.sh sets it. Re-runs skip pip when the pins are installed.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
build_type="${BUILD_TYPE:-Release}"

mapfile -t wanted < <(grep -vE '^\s*(#|$)' "$root/scripts/deps-debian.txt")
missing=()
for p in "${wanted[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -q
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# shellcheck disable=SC2086
cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="$build_type" ${CMAKE_ARGS:-}
if [ -n "${BUILD_TARGETS:-}" ]; then
  # shellcheck disable=SC2086
  cmake --build "$build_dir" --parallel "$(nproc)" --target ${BUILD_TARGETS}
else
  cmake --build "$build_dir" --parallel "$(nproc)"
fi

if [ "${MANYLIGHTS_PYTHON:-OFF}" = "ON" ]; then
  venv="$build_dir/venv"
  req="$root/scripts/requirements.txt"
  [ -x "$venv/bin/python" ] || { echo "setup: creating the Python venv $venv"; python3 -m venv "$venv"; }
  # Skip pip when every pin is already installed (fast re-runs).
  if ! "$venv/bin/python" - "$req" <<'PY'
import sys, importlib.metadata as md
for line in open(sys.argv[1]):
    line = line.split("#")[0].strip()
    if not line:
        continue
    name, _, want = line.partition("==")
    try:
        have = md.version(name)
    except md.PackageNotFoundError:
        sys.exit(1)
    if have != want:
        sys.exit(1)
PY
  then
    echo "setup: installing the pinned Python packages ($req)"
    "$venv/bin/python" -m pip install --disable-pip-version-check -q -r "$req"
  fi
  # DrJit (Mitsuba's llvm_ad_rgb variant) loads libLLVM at run time from DRJIT_LIBLLVM_PATH; Debian's libllvm19
  # puts it under the multiarch folder. A .pth line sets it for every start of the venv's python.
  llvm_lib="$(dpkg -L libllvm19 2>/dev/null | grep -E '/libLLVM(-19)?\.so(\.[0-9.]+)?$' | sort | head -n 1 || true)"
  site="$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
  if [ -n "$llvm_lib" ] && [ -e "$llvm_lib" ]; then
    printf "import os; os.environ.setdefault('DRJIT_LIBLLVM_PATH', '%s')\n" "$llvm_lib" > "$site/manylights_llvm.pth"
  else
    rm -f "$site/manylights_llvm.pth"
    echo "setup: warning: libllvm19 not found; Mitsuba will fall back to the slow scalar_rgb variant" >&2
  fi
  if ! "$venv/bin/python" -c "import mitsuba as mi, drjit as dr; mi.set_variant('llvm_ad_rgb'); dr.eval(dr.llvm.Float([1.0]) + 1)" \
       >/dev/null 2>&1; then
    echo "setup: warning: Mitsuba's llvm_ad_rgb variant does not load; scripts/reference.py falls back to scalar_rgb" >&2
  fi
  echo "setup: Python venv ready: $venv"
fi
