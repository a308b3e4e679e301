#!/usr/bin/env bash
# Runs every benchmark of docs/benchmarks.md from a clean checkout, making the data each needs,
# and rewrites that page's tables from the results.
#
#   deploy/bench.sh [--quick | --tiny] [--out DIR] [--no-build] [--docs | --no-docs]
#
# Writes DIR (default out/bench, or out/bench-quick / out/bench-tiny):
#   index.json     textile-index-bench --json (synthetic captures made by the bench itself)
#   query.json     textile-query-bench --json over a store it writes from the base set below
#   render.json    textile-render-bench --json (a procedural sample served in process)
#   features.json  features_benchmark's Google Benchmark JSON (--benchmark_out)
#   NAME.run.json  each run's command line, start time (UTC) and load average at the start;
#   machine.json   the cores, CPU model and kernel.
# The query bench's base set (DIR/benchbase): textile-synth captures (1000 classes of 4 captures,
# 128 x 128, 4 lights: one unrotated, three at random rotations) and their textile-features
# vectors (features.jsonl), read with the synth manifest naming the classes.
# The full run is what docs/benchmarks.md shows (the 1M-sample query store, about 10 GB at 9.6 KB
# a sample, is most of its time and disk; it is removed after the run). --quick runs the same
# benches at small sizes (sized for well under 20 minutes on 2 cores), --tiny at the smallest (a
# check that everything runs: about a minute); neither rewrites the page unless --docs is given.
# deploy/bench_tables.py does the rewriting.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD_DIR=${BUILD_DIR:-$ROOT/build}
BIN=$BUILD_DIR/bin
MODE=full OUT="" BUILD=1 DOCS=auto
while (($#)); do
  case $1 in
    --quick) MODE=quick; shift ;;
    --tiny) MODE=tiny; shift ;;
    --out) OUT=$2; shift 2 ;;
    --no-build) BUILD=0; shift ;;
    --docs) DOCS=1; shift ;;
    --no-docs) DOCS=0; shift ;;
    -h|--help) sed -n '2,21p' "$0"; exit 0 ;;
    *) echo "deploy/bench.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
if [[ $DOCS == auto ]]; then DOCS=$([[ $MODE == full ]] && echo 1 || echo 0); fi
OUT=${OUT:-$ROOT/out/bench$([[ $MODE == full ]] || echo "-$MODE")}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

if ((BUILD)); then BUILD_DIR=$BUILD_DIR "$ROOT/deploy/build.sh" >&2; fi
for tool in textile-synth textile-features textile-index textile-index-bench textile-query-bench \
    textile-render-bench features_benchmark; do
  [[ -x $BIN/$tool ]] || { echo "deploy/bench.sh: $BIN/$tool is missing (build first)" >&2; exit 1; }
done

# Sizes per mode. The full sizes are the commands docs/benchmarks.md shows.
case $MODE in
  full)
    INDEX=(--samples 240 --distinct 20 --sizes "256 512" --repeat 3 --ceiling-samples 4000
           --ceiling-size 64 --ceiling-ranks "2 4 8 16")
    BASE=(--classes 1000 --size 128) QUERY=(--samples 1000000 --concurrency 1,8 --brute-queries 1)
    RENDER=(--repeat 20 --cached 100) FEATURES=() ;;
  quick)
    INDEX=(--samples 48 --distinct 8 --sizes 128 --repeat 1 --ceiling-samples 400
           --ceiling-size 32 --ceiling-ranks "2 4")
    BASE=(--classes 100 --size 64) QUERY=(--samples 20000 --concurrency 1,2 --brute-queries 1)
    RENDER=(--repeat 5 --cached 20) FEATURES=() ;;
  tiny)
    INDEX=(--samples 8 --distinct 2 --sizes 32 --ranks 1 --ceiling-samples 20 --ceiling-size 16
           --ceiling-ranks 2)
    BASE=(--classes 10 --size 32) QUERY=(--samples 500 --concurrency 1 --brute-queries 1 --queries 10)
    RENDER=(--geometries plane --modes texture --size 64x64 --sample-size 32 --repeat 2 --cached 2)
    FEATURES=(--benchmark_filter='BM_BuildFilterSet/256|BM_Distance/2') ;;
esac
TABLES=gabor/normal,polarogram/gradient,combined/gradient,mr8/albedo,schmid/albedo,mr4/albedo,schmid/normal

# run NAME OUTPUT COMMAND...: COMMAND's stdout to OUTPUT, its stderr to OUT/NAME.log; records the
# command (paths relative to the checkout, the build directory as build/), the start time and the
# load average in OUT/NAME.run.json.
run() {
  local name=$1 output=$2; shift 2
  python3 - "$OUT/$name.run.json" "$BUILD_DIR/" "$ROOT/" "$@" <<'PY'
import json, shlex, sys, time
out, build, root = sys.argv[1:4]
words = [w.replace(build, "build/").replace(root, "") for w in sys.argv[4:]]
json.dump({"command": shlex.join(words),
           "started": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
           "load": open("/proc/loadavg").read().split()[0]}, open(out, "w"), indent=1)
PY
  echo "deploy/bench.sh: $name ($MODE)" >&2
  "$@" >"$output" 2>"$OUT/$name.log" || {
    echo "deploy/bench.sh: $name failed, see $OUT/$name.log" >&2; tail -5 "$OUT/$name.log" >&2; exit 1; }
}

python3 - "$OUT/machine.json" <<'PY'
import json, os, platform, sys
model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "")
json.dump({"cores": os.cpu_count(), "cpu": model, "kernel": platform.release()}, open(sys.argv[1], "w"), indent=1)
PY

run index "$OUT/index.json" "$BIN/textile-index-bench" "${INDEX[@]}" --json --work "$OUT/index-work"
rm -rf "$OUT/index-work"

# The query bench's base set: made once per DIR (kept for reruns), then a store of generated
# samples written by the bench's own setup (removed after the run).
BASE_DIR=$OUT/benchbase
if [[ ! -s $BASE_DIR/features.jsonl ]]; then
  rm -rf "$BASE_DIR"
  "$BIN/textile-synth" --out "$BASE_DIR/captures" "${BASE[@]}" --lights 4 --rotations 0 \
    --random-rotations 3 --noise 0.002 -q >&2
  "$BIN/textile-features" --list "$BASE_DIR/captures/manifest.jsonl" \
    --out "$BASE_DIR/features.jsonl.part" 2>"$OUT/benchbase.log"
  mv "$BASE_DIR/features.jsonl.part" "$BASE_DIR/features.jsonl"
fi
rm -rf "$OUT/query.db"
run query "$OUT/query.json" "$BIN/textile-query-bench" --db "$OUT/query.db" --setup \
  --base "$BASE_DIR/features.jsonl" --base-manifest "$BASE_DIR/captures/manifest.jsonl" \
  --noise 0.25 --k 10 --tables "$TABLES" --threads 2 "${QUERY[@]}" --json
rm -rf "$OUT/query.db"

run render "$OUT/render.json" "$BIN/textile-render-bench" "${RENDER[@]}" --json

run features /dev/null "$BIN/features_benchmark" "${FEATURES[@]}" --benchmark_format=console \
  --benchmark_out="$OUT/features.json" --benchmark_out_format=json

for f in index query render features; do
  python3 -m json.tool "$OUT/$f.json" >/dev/null || { echo "deploy/bench.sh: $OUT/$f.json is not valid JSON" >&2; exit 1; }
done
if ((DOCS)); then python3 "$ROOT/deploy/bench_tables.py" "$OUT" "$ROOT/docs/benchmarks.md"; fi
echo "deploy/bench.sh: results in $OUT" >&2
