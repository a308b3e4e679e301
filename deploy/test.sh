#!/usr/bin/env bash
# The test command (docs/install.md): installs what is missing, builds, and runs every test with
# ctest.
#   deploy/test.sh                       the normal build (build/), what .ci/run calls
#   deploy/test.sh --sanitize address    ASan + UBSan + LSan build in build-address/
#   deploy/test.sh --sanitize thread     TSan build in build-thread/
# Extra arguments after the options go to ctest (e.g. -R store, -L index).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SANITIZE=""
if [[ ${1:-} == --sanitize ]]; then
  SANITIZE=${2:?"--sanitize needs address or thread"}
  shift 2
  [[ $SANITIZE == address || $SANITIZE == thread ]] || {
    echo "test.sh: --sanitize takes address or thread, not '$SANITIZE'" >&2
    exit 2
  }
fi
if [[ -n $SANITIZE ]]; then
  BUILD_DIR=${BUILD_DIR:-$ROOT/build-$SANITIZE}
  CMAKE_ARGS="-DTEXTILE_SANITIZE=$SANITIZE"
else
  BUILD_DIR=${BUILD_DIR:-$ROOT/build}
  CMAKE_ARGS=""
fi
"$ROOT/deploy/install_deps.sh"
BUILD_DIR=$BUILD_DIR CMAKE_ARGS=$CMAKE_ARGS "$ROOT/deploy/build.sh"
# Open MPI refuses root without these; tests launch real mpirun.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
cd "$BUILD_DIR"
ctest --output-on-failure -j "$(nproc)" --timeout 900 "$@"
