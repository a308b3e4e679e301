#!/usr/bin/env bash
# The main job end to end on the embedded default catalogue (docs/install.md):
# installs missing packages, builds, generates the synthetic catalogue and indexes it with
# `mpirun -np 2 textile-index` into a RocksDB feature store (photometric stereo, integration,
# every feature method on every data type). Output in ${OUT_DIR:-out/quickstart}.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD_DIR=${BUILD_DIR:-$ROOT/build}
OUT_DIR=${OUT_DIR:-$ROOT/out/quickstart}
"$ROOT/deploy/install_deps.sh"
BUILD_DIR=$BUILD_DIR "$ROOT/deploy/build.sh"
BIN=$BUILD_DIR/bin

MPI_FLAGS=(--oversubscribe)
if [[ $(id -u) -eq 0 ]]; then MPI_FLAGS+=(--allow-run-as-root); fi

rm -rf "$OUT_DIR"
mkdir -p "$OUT_DIR"
"$BIN/textile-synth" --default-catalogue --out "$OUT_DIR/catalogue" --quiet
mpirun "${MPI_FLAGS[@]}" -np 2 "$BIN/textile-index" --catalogue "$OUT_DIR/catalogue/manifest.jsonl" \
  --db "$OUT_DIR/store" --ps-method robust --summary "$OUT_DIR/index_summary.json" > /dev/null
# The surfaces as files people can open (npy + PNG maps), exported from the store (the same bytes
# textile-reconstruct writes, without reconstructing again), and a check of every record.
"$BIN/textile-store" export --db "$OUT_DIR/store" --out "$OUT_DIR/surfaces" > /dev/null
"$BIN/textile-store" verify --db "$OUT_DIR/store" > /dev/null
echo "quickstart: catalogue  $OUT_DIR/catalogue ($(wc -l < "$OUT_DIR/catalogue/manifest.jsonl") samples)"
echo "quickstart: store      $OUT_DIR/store (summary $OUT_DIR/index_summary.json)"
echo "quickstart: surfaces   $OUT_DIR/surfaces (normal/albedo/height .npy, albedo.png, normalmap.png, mask.png)"

# The query service on the store: start it on a free port, print one sample's best matches
# (default fused ranking), stop it with SIGTERM (it drains and exits 0).
"$BIN/textile-query-server" --db "$OUT_DIR/store" --listen 127.0.0.1:0 \
  > "$OUT_DIR/query_server.out" 2> "$OUT_DIR/query_server.log" &
SERVER=$!
for _ in $(seq 1 600); do
  grep -q '^listening on ' "$OUT_DIR/query_server.out" && break
  kill -0 "$SERVER" 2> /dev/null || break
  sleep 0.1
done
ADDRESS=$(sed -n 's/^listening on //p' "$OUT_DIR/query_server.out")
if [[ -z $ADDRESS ]]; then
  echo "quickstart: textile-query-server did not start:" >&2
  cat "$OUT_DIR/query_server.log" >&2
  exit 1
fi
QUERY_ID=$(sed -n 's/.*"id": *"\([^"]*\)".*/\1/p' "$OUT_DIR/catalogue/manifest.jsonl" | head -1)
echo "quickstart: query server $ADDRESS; the samples most like $QUERY_ID:"
"$BIN/textile-query" --server "$ADDRESS" --id "$QUERY_ID" --k 5
kill -TERM "$SERVER"
wait "$SERVER"
echo "quickstart: query server stopped"
# The evaluation report of the embedded catalogue (docs/evaluation.md): a short run of every
# experiment (--quick) with this catalogue as a labelled set.
"$BIN/textile-eval" --out "$OUT_DIR/eval" --quick --catalogue "$OUT_DIR/catalogue/manifest.jsonl" \
  > "$OUT_DIR/eval.log" 2>&1 || { echo "quickstart: textile-eval failed, see $OUT_DIR/eval.log"; exit 1; }
echo "quickstart: report     $OUT_DIR/eval/report.md (charts and results.json beside it)"
