#!/usr/bin/env bash
# Reproduces the fusion study (docs/evaluation.md, "Fused rankings"): writes the synthetic
# catalogues the defaults were chosen and checked on, then runs textile-fusion-study on them and on
# ../shared/data (when present).
#   deploy/fusion_study.sh [OUT]      (default out/fusion; build first: deploy/build.sh)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${BIN:-$ROOT/build/bin}
OUT=${1:-$ROOT/out/fusion}
DATA=${DATA:-$ROOT/../shared/data}
mkdir -p "$OUT"

synth() {  # NAME textile-synth-options...
  [[ -f $OUT/$1/manifest.jsonl ]] || "$BIN/textile-synth" --out "$OUT/$1" "${@:2}" -q
}
pair() {  # NAME A B: one manifest of two catalogues (same textiles), ids prefixed by catalogue
  for c in "$2" "$3"; do
    sed "s/\"id\":\"/\"id\":\"$c:/; s/\"path\":\"/\"path\":\"$c\//" "$OUT/$c/manifest.jsonl"
  done > "$OUT/$1.jsonl"
}

# The thesis's protocol (docs/design.md, "Evaluation": 20 textiles x 4 random orientations x 3
# lights) at 256 x 256, and a larger catalogue whose 60 textiles share colours.
synth thesis --size 256 --classes 20 --random-rotations 4 --lights 3 --noise 0.002 --seed 1
synth many --size 128 --classes 60 --random-rotations 3 --lights 4 --slant 50 --noise 0.002 --seed 3
# The same textiles (same seed) captured twice: "lab" 4 lights at slant 50, noise 0.002, and
# "field" 3 lights at slant 35, noise 0.01, specular 0.15, at other rotations; "noisy" differs
# from "lab" only in noise (0.01).
for seed in 5 6; do
  synth lab$seed --size 128 --classes 40 --random-rotations 2 --lights 4 --slant 50 --noise 0.002 --seed $seed
  synth field$seed --size 128 --classes 40 --rotations 25,110 --lights 3 --slant 35 --noise 0.01 \
    --specular 0.15 --seed $seed
  pair conditions$seed lab$seed field$seed
done
synth noisy5 --size 128 --classes 40 --rotations 25,110 --lights 4 --slant 50 --noise 0.01 --seed 5
pair noise5 lab5 noisy5

sets=()
[[ -d $DATA/brodatz-rotated ]] && sets+=(--brodatz "$DATA/brodatz-rotated")
[[ -d $DATA/kth-tips-gray ]] && sets+=(--kth "$DATA/kth-tips-gray")
"$BIN/textile-fusion-study" "${sets[@]}" \
  --catalogue "$OUT/thesis/manifest.jsonl" --catalogue "$OUT/many/manifest.jsonl" \
  --catalogue "$OUT/conditions6.jsonl" --catalogue "$OUT/conditions5.jsonl" \
  --catalogue "$OUT/noise5.jsonl" \
  --greedy-exclude combined polarogram --json "$OUT/study.json" | tee "$OUT/study.txt"
