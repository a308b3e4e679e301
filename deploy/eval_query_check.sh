#!/usr/bin/env bash
# The report's figures through the service (docs/evaluation.md): the report's retrieval figures
# equal what a user gets from the query service for the same settings. For every set (rotated
# Brodatz: gallery = the 0 deg tiles indexed as plain images, queries = every rotated tile uploaded
# as an image; KTH-TIPS and catalogues: all against all with --exclude-self):
#   textile-eval --write-sets   the samples as the report reads them (Brodatz tiles as PNG)
#   textile-index               the gallery into a RocksDB store
#   textile-query-server        on 127.0.0.1:0 (the port it prints)
#   textile-query --list QUERIES --json --k GALLERY_SIZE   per ranking of the report's set:
#       the default fused ranking (no --method), the best single table (--method --data), with
#       --all every ranking of the set (--fuse TABLE for the other fused ones)
#   textile-eval-check score    P@1 and mAP of those lines with the report's scorer
#       (query::Judge / query::Score), printed beside the report's results.json row; a
#       difference beyond --tolerance fails the run.
#
#   deploy/eval_query_check.sh [--results FILE] [--all] [--out DIR] [--tolerance X]
#       [--brodatz DIR] [--kth DIR] [--catalogue MANIFEST]... [--every N]
# Without --results the report's retrieval part is computed first (textile-eval --skip-synthetic
# on the same sets, OUT/eval/results.json); without set flags the sets of ../shared/data.
# Exit 0: every ranking equal; 1: a difference; 2: a step failed.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${BIN:-$ROOT/build/bin}
DATA=${DATA:-$ROOT/../shared/data}
OUT=$ROOT/out/eval_query_check
results="" all=() tolerance=() sets=() every=()
while (($#)); do
  case $1 in
    --results) results=$2; shift 2 ;;
    --all) all=(--all); shift ;;
    --out) OUT=$2; shift 2 ;;
    --tolerance) tolerance=(--tolerance "$2"); shift 2 ;;
    --brodatz | --kth | --catalogue) sets+=("$1" "$2"); shift 2 ;;
    --every) every=(--every "$2"); shift 2 ;;
    *) echo "eval_query_check: unknown argument $1" >&2; exit 2 ;;
  esac
done
if ((${#sets[@]} == 0)); then
  [[ -d $DATA/brodatz-rotated ]] && sets+=(--brodatz "$DATA/brodatz-rotated")
  [[ -d $DATA/kth-tips-gray ]] && sets+=(--kth "$DATA/kth-tips-gray")
  ((${#sets[@]})) || { echo "eval_query_check: no sets (none given, none in $DATA)" >&2; exit 2; }
fi
fail() { echo "eval_query_check: $*" >&2; exit 2; }
rm -rf "$OUT/sets" "$OUT/stores" "$OUT/rankings"
mkdir -p "$OUT/stores" "$OUT/rankings"
printf 'set\ttable\tquery_p_at_1\tquery_map\treport_p_at_1\treport_map\tresult\n' > "$OUT/summary.tsv"

"$BIN/textile-eval" --write-sets "$OUT/sets" "${sets[@]}" "${every[@]}" || fail "textile-eval --write-sets failed"
if [[ -z $results ]]; then
  "$BIN/textile-eval" --out "$OUT/eval" --skip-synthetic --seed 1 "${sets[@]}" "${every[@]}" \
    || fail "textile-eval failed"
  results=$OUT/eval/results.json
fi

server=""
stop_server() {
  [[ -n $server ]] || return 0
  kill -TERM "$server" 2>/dev/null || true
  local status=0
  wait "$server" || status=$?
  server=""
  ((status == 0)) || fail "textile-query-server exited $status after SIGTERM"
}
trap 'stop_server' EXIT

different=0
for dir in "$OUT"/sets/*/; do
  name=$(basename "$dir")
  exclude=()
  cmp -s "$dir/gallery.jsonl" "$dir/queries.jsonl" && exclude=(--exclude-self)
  gallery_size=$(grep -c . "$dir/gallery.jsonl")
  echo "== $name: $gallery_size gallery samples, $(grep -c . "$dir/queries.jsonl") queries${exclude:+ (all against all, --exclude-self)}"
  "$BIN/textile-index" --catalogue "$dir/gallery.jsonl" --db "$OUT/stores/$name" \
    --summary "$OUT/stores/$name.summary.json" > /dev/null || fail "textile-index $name failed"
  tables=$("$BIN/textile-eval-check" tables --results "$results" --set "$name" "${all[@]}")

  # Port 0: the server prints the port it got. One query scale: the report ranks the uploads as
  # they are (docs/query.md, "Zoomed queries").
  : > "$OUT/stores/$name.server.out"
  "$BIN/textile-query-server" --db "$OUT/stores/$name" --listen 127.0.0.1:0 --tables "$tables" \
    --query-scales 1 --catch-up-interval 0 > "$OUT/stores/$name.server.out" 2> "$OUT/stores/$name.server.err" &
  server=$!
  address=""
  for _ in $(seq 600); do
    address=$(sed -n 's/^listening on //p' "$OUT/stores/$name.server.out" || true)
    [[ -n $address ]] && break
    kill -0 "$server" 2>/dev/null || fail "textile-query-server exited: $(cat "$OUT/stores/$name.server.err")"
    sleep 0.2
  done
  [[ -n $address ]] || fail "textile-query-server printed no 'listening on' line"

  while IFS=$'\t' read -r table args; do
    out="$OUT/rankings/$name.$(echo "$table" | tr -c 'A-Za-z0-9_.-' '_' | cut -c1-120).jsonl"
    if [[ -n $args ]]; then how="textile-query $args"; else how="textile-query without --method: the default fused ranking"; fi
    echo "-- $name $table ($how)"
    # shellcheck disable=SC2086  # args: the flags textile-eval-check plan printed, split on spaces
    "$BIN/textile-query" --server "$address" --list "$dir/queries.jsonl" --json --k "$gallery_size" \
      "${exclude[@]}" $args > "$out" || fail "textile-query failed for $name $table"
    status=0
    "$BIN/textile-eval-check" score --gallery "$dir/gallery.jsonl" --queries "$dir/queries.jsonl" \
      --rankings "$out" "${exclude[@]}" --results "$results" --set "$name" --table "$table" \
      "${tolerance[@]}" --summary "$OUT/summary.tsv" || status=$?
    ((status <= 1)) || fail "textile-eval-check score failed for $name $table"
    ((status == 0)) || different=1
  done < <("$BIN/textile-eval-check" plan --results "$results" --set "$name" "${all[@]}")
  stop_server
done
if ((different)); then
  cat "$OUT/summary.tsv"
  echo "eval_query_check: DIFFERENT: textile-query's figures differ from $results" >&2
  exit 1
fi
cat "$OUT/summary.tsv"
echo "eval_query_check: every ranking equal to $results"
