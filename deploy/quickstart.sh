#!/usr/bin/env bash
# The main job end to end on the embedded default catalogue (README, "Two commands"):
# installs missing packages, builds, generates the synthetic catalogue, reconstructs every
# sample (maps + summary). Output in ${OUT_DIR:-out/quickstart}.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD_DIR=${BUILD_DIR:-$ROOT/build}
OUT_DIR=${OUT_DIR:-$ROOT/out/quickstart}
"$ROOT/deploy/install_deps.sh"
BUILD_DIR=$BUILD_DIR "$ROOT/deploy/build.sh"
BIN=$BUILD_DIR/bin

rm -rf "$OUT_DIR"
mkdir -p "$OUT_DIR"
"$BIN/textile-synth" --default-catalogue --out "$OUT_DIR/catalogue" --quiet
"$BIN/textile-reconstruct" --list "$OUT_DIR/catalogue/manifest.jsonl" --out "$OUT_DIR/surfaces" \
  --method robust
echo "quickstart: catalogue in $OUT_DIR/catalogue, surfaces and summary.json in $OUT_DIR/surfaces"
