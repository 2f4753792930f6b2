#!/usr/bin/env bash
# The main job on an embedded default: installs missing packages, builds, and runs `recal demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/deps.sh
./scripts/build.sh build >/dev/null
exec ./build/apps/recal/recal demo "$@"
