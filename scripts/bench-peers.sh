#!/usr/bin/env bash
# Builds recal-peers against Debian's PCL and Open3D and runs it: PCL, Open3D and recal registration side by side on
# the same clouds, one thread each (docs/PEERS.md). Installs libpcl-dev and libopen3d-dev when missing (the normal
# build and tests never need them). Writes bench/results/peers.csv and bench/results/peers.md and prints the tables.
# Also builds recal-generalization-pcl, PCL on the cases of `recal experiment generalization --export-cases DIR`
# (run by hand, docs/RESULTS.md section 9: build-peers/bench/peers/recal-generalization-pcl DIR --csv pcl.csv).
#
# Usage: scripts/bench-peers.sh [recal-peers options...]   e.g. --cases bun0_bun4,workcell_5cm --repetitions 7
#        scripts/bench-peers.sh --help
# RECAL_JOBS sets the build parallelism (default: all cores). A full run takes ~20 CPU minutes (PCL's NDT is half).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/deps.sh libpcl-dev libopen3d-dev
build_dir=build-peers
if [[ ! -f "$build_dir/CMakeCache.txt" || ! -f "$build_dir/Makefile" ]]; then  # none yet, or a configure failed
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DRECAL_BUILD_PEERS=ON -DRECAL_BUILD_TESTS=OFF >/dev/null
fi
cmake --build "$build_dir" --target recal-peers recal-generalization-pcl -j "${RECAL_JOBS:-$(nproc)}"

mkdir -p bench/results
echo "[recal] $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')), load average" \
     "$(cut -d' ' -f1-3 /proc/loadavg)"
# One thread everywhere; passive OpenMP waits so that an idle runtime does not spin on the other core.
OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE "$build_dir/bench/peers/recal-peers" \
  --csv bench/results/peers.csv --markdown bench/results/peers.md "$@"
