#!/usr/bin/env bash
# Prints the shared real-data directory for tests: $RECAL_SHARED_DATA, ../shared/data next to this checkout, or,
# for a clone of a local checkout (as CI makes), ../shared/data next to the repository it was cloned from.
# Prints nothing when none exists.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ -n "${RECAL_SHARED_DATA:-}" ]]; then
  echo "$RECAL_SHARED_DATA"
  exit 0
fi
candidates=("$PWD/../shared/data")
origin=$(git config --get remote.origin.url 2>/dev/null || true)
if [[ -n "$origin" && -d "$origin" ]]; then
  candidates+=("$origin/../shared/data")
fi
for c in "${candidates[@]}"; do
  if [[ -d "$c" ]]; then
    (cd "$c" && pwd)
    exit 0
  fi
done
