#!/usr/bin/env bash
# Fuzzes every decoder (docs/operations.md, "Fuzzing"): builds the libFuzzer targets with clang
# (-fsanitize=fuzzer,address,undefined) into ${BUILD_DIR:-build-fuzz}, runs each for SECONDS
# (default 60) on a copy of its seed corpus (tests/fuzz/corpus/TARGET/), and prints one line per
# target: `TARGET execs/s crashes`. New inputs go to out/fuzz/corpus/TARGET/, crashing ones to
# out/fuzz/crashes/TARGET/ (copy one into tests/fuzz/corpus/TARGET/ to keep it as a regression).
#   deploy/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SECONDS_PER_TARGET=${1:-60}
shift || true
BUILD_DIR=${BUILD_DIR:-$ROOT/build-fuzz}
OUT=${OUT_DIR:-$ROOT/out/fuzz}
"$ROOT/deploy/install_deps.sh" >&2
if [[ ! -f $BUILD_DIR/CMakeCache.txt ]]; then
  cmake -S "$ROOT" -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DTEXTILE_SANITIZE=address -DTEXTILE_FUZZ=ON >&2
fi
cmake --build "$BUILD_DIR" -j "$(nproc)" --target fuzzers >&2

targets=("$@")
if ((${#targets[@]} == 0)); then
  for f in "$BUILD_DIR"/bin/fuzz/*_fuzzer; do targets+=("$(basename "${f%_fuzzer}")"); done
fi
status=0
for t in "${targets[@]}"; do
  mkdir -p "$OUT/corpus/$t" "$OUT/crashes/$t" "$OUT/logs"
  log=$OUT/logs/$t.log
  # -rss_limit_mb/-malloc_limit_mb: a size taken on trust from the input is a finding, not an OOM
  # of the machine. Exit status 1 is libFuzzer's "found a crash".
  "$BUILD_DIR/bin/fuzz/${t}_fuzzer" -max_total_time="$SECONDS_PER_TARGET" -print_final_stats=1 \
    -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10 \
    -artifact_prefix="$OUT/crashes/$t/" "$OUT/corpus/$t" "$ROOT/tests/fuzz/corpus/$t" \
    > "$log" 2>&1 || status=1
  execs=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  crashes=$(find "$OUT/crashes/$t" -type f | wc -l)
  echo "$t ${execs:-0} $crashes"
done
exit $status
