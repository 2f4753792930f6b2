#!/usr/bin/env bash
# Configures (once) and builds recal. Usage: scripts/build.sh [build-dir] [extra cmake -D options ...]
# RECAL_BUILD_TYPE chooses the build type (default Release); RECAL_JOBS the parallelism (default: all cores);
# RECAL_TARGET one target to build (default: all, tests and benchmarks included).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${1:-build}
shift || true
jobs=${RECAL_JOBS:-$(nproc)}
# A configure that failed (a package missing) leaves CMakeCache.txt but no build files: configure again then.
if [[ ! -f "$build_dir/CMakeCache.txt" || ( ! -f "$build_dir/Makefile" && ! -f "$build_dir/build.ninja" ) ]]; then
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="${RECAL_BUILD_TYPE:-Release}" "$@" >/dev/null
elif [[ $# -gt 0 ]]; then
  cmake "$build_dir" "$@" >/dev/null
fi
target=${RECAL_TARGET:-}
cmake --build "$build_dir" -j "$jobs" ${target:+--target "$target"}
