#!/usr/bin/env bash
# The evaluation report (docs/evaluation.md): textile-eval on the real sets of
# ../shared/data (rotated Brodatz, KTH-TIPS, DiLiGenT) and the synthetic experiments, seed 1.
# ~25 min on 2 cores (thesis experiment at 512 x 512 ~10 min, retrieval sweeps ~7 min).
# Output in ${OUT_DIR:-out/eval}: report.md, its PNG charts, results.json, speed_accuracy.*.
# Extra arguments go to textile-eval (e.g. --quick, --every 2, --catalogue MANIFEST).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD_DIR=${BUILD_DIR:-$ROOT/build}
OUT_DIR=${OUT_DIR:-$ROOT/out/eval}
DATA=${DATA:-$ROOT/../shared/data}
cmake --build "$BUILD_DIR" --target textile-eval
sets=()
[[ -d $DATA/brodatz-rotated ]] && sets+=(--brodatz "$DATA/brodatz-rotated")
[[ -d $DATA/kth-tips-gray ]] && sets+=(--kth "$DATA/kth-tips-gray")
[[ -d $DATA/diligent ]] && sets+=(--diligent "$DATA/diligent")
"$BUILD_DIR/bin/textile-eval" --out "$OUT_DIR" --seed 1 "${sets[@]}" "$@"
