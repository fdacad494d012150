#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and runs each for a fixed time on its seed corpus.
#   tests/fuzz/run.sh [SECONDS] [TARGET ...]     default: 60 s each, all of scene capture settings gltf vdb
#   FUZZ_BUILD_DIR  build folder (default: build-fuzz)   MANYLIGHTS_EXE  for the settings registry (optional)
#   FUZZ_JOBS       targets run at the same time (default 1)
# A crash, an exception other than InputError, a leak, a hang (> 10 s on one input) or more than 2 GiB makes the
# run fail; the input is kept under FUZZ_BUILD_DIR/fuzz-artifacts/TARGET/ (add it to tests/bad_input/ with its
# expected error). New coverage-increasing inputs accumulate in FUZZ_BUILD_DIR/fuzz-corpus/TARGET/ between runs.
# Prints one line per target: executions, executions/s, coverage (edges, features), corpus size.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(scene capture settings gltf vdb)
build="${FUZZ_BUILD_DIR:-$root/build-fuzz}"
case "$build" in /*) ;; *) build="$root/$build" ;; esac

mkdir -p "$build"
CC=clang-16 CXX=clang++-16 cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DMANYLIGHTS_FUZZ=ON -DMANYLIGHTS_BUILD_TESTS=OFF > "$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
exe="${MANYLIGHTS_EXE:-}"
extra=()
[ -n "$exe" ] && [ -x "$exe" ] || { exe="$build/app/manylights"; extra=(manylights); }
# fuzz_vdb writes the VDB seeds, so it is always built.
ninja -C "$build" $(printf 'fuzz_%s ' "${targets[@]}") fuzz_vdb "${extra[@]}"

export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$root/tests/fuzz/ubsan.supp"
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0"
export ASAN_SYMBOLIZER_PATH="${ASAN_SYMBOLIZER_PATH:-$(command -v llvm-symbolizer || true)}"
corpus="$build/fuzz-corpus"
"$exe" settings --json > "$build/settings.json"
rm -rf "$corpus/seeds"
python3 "$root/tests/fuzz/make_corpus.py" --root "$root" --out "$corpus/seeds" --settings-json "$build/settings.json"
ML_FUZZ_WRITE_SEEDS="$corpus/seeds/vdb" "$build/tests/fuzz/fuzz_vdb"

status=0
run_target() {
  local t="$1" dict=() log="$build/fuzz-$1.log"
  mkdir -p "$corpus/$t" "$build/fuzz-artifacts/$t"
  [ -f "$corpus/seeds/$t.dict" ] && dict=(-dict="$corpus/seeds/$t.dict")
  set +e
  # fuzz_vdb reads each file in a child process (VdbLoader.cpp): libFuzzer's per-malloc limit would fire inside the
  # child (whose failure is the parent's refusal, as in the program), so only the parent's RSS is limited there.
  local malloc_limit=2048
  [ "$t" = vdb ] && malloc_limit=1048576
  "$build/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=$malloc_limit \
    -max_len=1048576 -print_final_stats=1 -artifact_prefix="$build/fuzz-artifacts/$t/" "${dict[@]}" \
    "$corpus/$t" "$corpus/seeds/$t" > "$log" 2>&1
  local rc=$?
  set -e
  local execs cov ft units
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  cov=$(grep -oE 'cov: [0-9]+ ft: [0-9]+ corp: [0-9]+' "$log" | tail -1)
  units=$(find "$corpus/$t" -type f | wc -l)
  if [ $rc -eq 0 ]; then
    echo "fuzz $t: ok, ${execs:-?} executions in ${seconds} s ($(( ${execs:-0} / seconds ))/s), ${cov:-no coverage line}, corpus $units"
  else
    echo "fuzz $t: FAILED (exit $rc): see $log and $build/fuzz-artifacts/$t/"
    grep -E 'ERROR|SUMMARY|not an InputError|Test unit written' "$log" | head -8
    return 1
  fi
}
jobs_max="${FUZZ_JOBS:-1}"
pids=()
for t in "${targets[@]}"; do
  run_target "$t" &
  pids+=($!)
  while [ "$(jobs -rp | wc -l)" -ge "$jobs_max" ]; do sleep 1; done
done
for p in "${pids[@]}"; do wait "$p" || status=1; done
exit $status
