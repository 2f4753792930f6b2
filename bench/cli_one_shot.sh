#!/usr/bin/env bash
# One-shot `recal recalibrate` process wall time for the simulated 10 cm camera bump, with the saved reference model
# (loaded) beside the path that builds the model from the reference frames (--no-saved-model), and the process
# start alone (`recal version`) as the floor. Prints CSV: case,runs,median_wall_ms,median_cpu_ms.
# Usage: bench/cli_one_shot.sh [RECAL_BINARY] [RUNS]   (default build/apps/recal/recal, 21 runs)
set -euo pipefail
recal=${1:-build/apps/recal/recal}
runs=${2:-21}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$recal" simulate --scenario camera-bump --variant x10 --frames 5 --out "$work/cell" >/dev/null
args=(recalibrate --reference "$work/cell/reference" --current "$work/cell/current")
"$recal" "${args[@]}" >/dev/null  # builds and saves the model once

# Median wall and CPU (user + sys) time [ms] of `runs` runs of the command given.
measure() {
  local name=$1
  shift
  local walls=() cpus=()
  for ((i = 0; i < runs; ++i)); do
    local t
    t=$( { TIMEFORMAT='%3R %3U %3S'; time "$@" >/dev/null 2>&1; } 2>&1 | tail -1)
    read -r wall user sys <<<"$t"
    walls+=("$(awk -v w="$wall" 'BEGIN {printf "%.0f", w * 1000}')")
    cpus+=("$(awk -v u="$user" -v s="$sys" 'BEGIN {printf "%.0f", (u + s) * 1000}')")
  done
  local mw mc
  mw=$(printf '%s\n' "${walls[@]}" | sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
  mc=$(printf '%s\n' "${cpus[@]}" | sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
  echo "$name,$runs,$mw,$mc"
}

echo "case,runs,median_wall_ms,median_cpu_ms"
measure process_start "$recal" version
measure saved_model_loaded "$recal" "${args[@]}"
measure model_rebuilt "$recal" "${args[@]}" --no-saved-model
