#!/usr/bin/env bash
# The main job on an embedded default: installs missing packages, builds, and runs `recal demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/deps.sh
# Only the CLI the demo runs: the tests and benchmarks are the test command's to build.
RECAL_TARGET=recal ./scripts/build.sh build >/dev/null
exec ./build/apps/recal/recal demo "$@"
