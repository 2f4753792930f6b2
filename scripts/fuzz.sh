#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang with AddressSanitizer + UndefinedBehaviorSanitizer, build dir
# build-fuzz) and runs each for SECONDS (default 60), then prints the executions per target.
# Usage: scripts/fuzz.sh [SECONDS]
#   RECAL_FUZZ_TARGETS="pcd ply"  run only these targets (default: all of fuzz/*_fuzzer.cpp)
#   RECAL_FUZZ_JOBS=2             run this many targets at once (default 1)
#   RECAL_JOBS=2                  build parallelism (default: all cores)
# The corpus of each target grows in build-fuzz/corpus/<target> across runs; seeds are rewritten by the targets
# themselves into build-fuzz/seeds/<target>. A finding is saved as build-fuzz/findings/<target>-crash-... (reproduce:
# build-fuzz/fuzz/fuzz_<target> FILE) and makes the script exit 1.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
build_dir=build-fuzz
jobs=${RECAL_JOBS:-$(nproc)}

# The fuzzers' own packages: clang and its sanitizer and libFuzzer runtimes (the test command needs neither).
./scripts/deps.sh clang libclang-rt-14-dev

all_targets=()
for f in fuzz/*_fuzzer.cpp; do
  name=$(basename "$f" _fuzzer.cpp)
  all_targets+=("$name")
done
read -r -a targets <<< "${RECAL_FUZZ_TARGETS:-${all_targets[*]}}"

if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
  # -O1 with assertions (Eigen's bounds checks stay on) and debug info for readable reports.
  cmake -S . -B "$build_dir" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
        -DRECAL_SANITIZE="address;undefined" -DRECAL_BUILD_FUZZERS=ON -DRECAL_BUILD_TESTS=OFF \
        -DRECAL_BUILD_BENCH=OFF >/dev/null
fi
build_targets=()
for t in "${targets[@]}"; do build_targets+=(--target "fuzz_$t"); done
cmake --build "$build_dir" -j "$jobs" "${build_targets[@]}"

mkdir -p "$build_dir/findings" "$build_dir/logs"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

dict_of() {
  case "$1" in
    calibration_json | ground_truth_json) echo fuzz/dicts/json.dict ;;
    scene_json) echo fuzz/dicts/scene.dict ;;
    intrinsics_yaml) echo fuzz/dicts/yaml.dict ;;
    recording_png) echo fuzz/dicts/png.dict ;;
    azure_mkv) echo fuzz/dicts/mkv.dict ;;
    *) echo "fuzz/dicts/$1.dict" ;;
  esac
}

# Largest input [bytes]: a Matroska seed holds two raw 320x288 16-bit frames; text formats stay small so that
# mutations stay cheap, but large enough for deep nesting and long headers.
max_len_of() {
  case "$1" in
    azure_mkv) echo 600000 ;;
    *) echo 32768 ;;
  esac
}

run_target() {
  local t=$1 binary="$build_dir/fuzz/fuzz_$1"
  local corpus="$build_dir/corpus/$t" seeds="$build_dir/seeds/$t"
  rm -rf "$seeds"
  mkdir -p "$corpus"
  "$binary" --write-seeds="$seeds"
  local dict
  dict=$(dict_of "$t")
  local args=(-max_total_time="$seconds" -print_final_stats=1 -max_len="$(max_len_of "$t")" -timeout=25
              -rss_limit_mb=2048 -artifact_prefix="$build_dir/findings/$t-")
  [[ -f "$dict" ]] && args+=(-dict="$dict")
  "$binary" "${args[@]}" "$corpus" "$seeds" >"$build_dir/logs/$t.log" 2>&1
}

pids=()
names=()
status=0
wait_one() {
  local pid=${pids[0]} name=${names[0]}
  pids=("${pids[@]:1}")
  names=("${names[@]:1}")
  if ! wait "$pid"; then
    echo "[recal] fuzz_$name found a problem: see $build_dir/logs/$name.log and $build_dir/findings/" >&2
    status=1
  fi
}
for t in "${targets[@]}"; do
  [[ -x "$build_dir/fuzz/fuzz_$t" ]] || { echo "[recal] no fuzz target $t" >&2; exit 2; }
  run_target "$t" &
  pids+=($!)
  names+=("$t")
  while [[ ${#pids[@]} -ge ${RECAL_FUZZ_JOBS:-1} ]]; do wait_one; done
done
while [[ ${#pids[@]} -gt 0 ]]; do wait_one; done

printf '%-20s %14s %10s %8s %8s\n' target executions exec/s corpus seconds
for t in "${targets[@]}"; do
  log="$build_dir/logs/$t.log"
  stat() { grep -o "stat::$1: *[0-9]*" "$log" | tail -1 | grep -o '[0-9]*$' || echo "?"; }
  runs=$(stat number_of_executed_units)
  rate=$(stat average_exec_per_sec)
  corpus=$(find "$build_dir/corpus/$t" -type f | wc -l)
  printf '%-20s %14s %10s %8s %8s\n' "$t" "$runs" "$rate" "$corpus" "$seconds"
done
exit "$status"
