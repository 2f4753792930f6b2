#!/usr/bin/env bash
# ThreadSanitizer run of the tests that call the library from several threads (docs/RELIABILITY.md).
# Usage: scripts/tsan.sh
#
# Built with clang and LLVM's OpenMP runtime (libomp) in build-tsan: GCC's libgomp is not instrumented, so TSan
# cannot see its barriers and reports every parallel region as a race. libomp's OMPT interface with the Archer tool
# (libarcher.so) tells TSan about OpenMP's synchronisation instead; the uninstrumented runtime itself is ignored.
# Runs the thread suites: reliability's concurrent-use tests (4 std::threads over shared objects, each with 1 and 2
# OpenMP threads inside) and the geometry, search and registration suites, whose tests run with several OpenMP
# threads and compare to one.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=build-tsan
jobs=${RECAL_JOBS:-$(nproc)}

./scripts/deps.sh clang libclang-rt-14-dev libomp-14-dev

archer=/usr/lib/llvm-14/lib/libarcher.so
[[ -f "$archer" ]] || { echo "[recal] $archer is missing (package libomp-14-dev)" >&2; exit 2; }

if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
  cmake -S . -B "$build_dir" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
        -DRECAL_SANITIZE=thread -DRECAL_BUILD_BENCH=OFF >/dev/null
fi
suites=(reliability geometry search registration)
build_targets=(--target recal)
for s in "${suites[@]}"; do build_targets+=(--target "test_$s"); done
cmake --build "$build_dir" -j "$jobs" "${build_targets[@]}"

data=$(./scripts/find-shared-data.sh)
[[ -n "$data" ]] && export RECAL_SHARED_DATA="$data"
export OMP_TOOL_LIBRARIES="$archer"
export ARCHER_OPTIONS=${ARCHER_OPTIONS:-verbose=0}
# ignore_noninstrumented_modules: libomp's own locks and GDAL's (under OpenCV's PNG encoder) are not instrumented;
# TSan would report their internal mutexes (a mutex initialised by a libomp worker and locked by the caller, GDAL's
# lock order) as races in recal's threads.
export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:exitcode=86:ignore_noninstrumented_modules=1}
status=0
run() {
  local suite=$1
  shift
  echo "[recal] ThreadSanitizer: test_$suite $*"
  "$build_dir/tests/test_$suite" --gtest_brief=1 "$@" || status=1
}
# Of the reliability suite only the concurrent-use tests: the bad-input rows run the CLI single-threaded.
run reliability --gtest_filter='*ConcurrentUse*'
for s in geometry search registration; do run "$s"; done
exit "$status"
