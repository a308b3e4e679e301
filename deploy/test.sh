#!/usr/bin/env bash
# The test command (README): installs what is missing, builds, and runs every test with ctest.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD_DIR=${BUILD_DIR:-$ROOT/build}
"$ROOT/deploy/install_deps.sh"
BUILD_DIR=$BUILD_DIR "$ROOT/deploy/build.sh"
# Open MPI refuses root without these; tests launch real mpirun.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
cd "$BUILD_DIR"
ctest --output-on-failure -j "$(nproc)" --timeout 900
