#!/usr/bin/env bash
# The soak (docs/operations.md, "Load and soak"): textile-query-server and textile-render-server
# together on loopback for a bounded time under mixed load while textile-index adds samples to
# their store. Not part of CI.
#
#   deploy/soak.sh [--minutes M] [--out DIR] [--query-concurrency C] [--render-clients R]
#                  [--index-every S] [--add N] [--reindex N] [--window S] [--query-wrapper CMD]
#
# Load: textile-query-load rounds (stored ids, the default fused ranking and polarogram/normal
# in turn) at concurrency C; R render clients looping textile-render --server over the stored ids
# with random geometries and cameras (so both cache hits and fresh renders); every S seconds
# textile-index adds the next N (default 2; 0: none, a constant catalogue) samples of the catalogue to the store (the query server catches
# up as a secondary; the render server reads the store as it was opened); --reindex N instead
# re-indexes (--force) the next N stored samples in turn: the catch-up work of adding, at a
# constant catalogue (each re-indexed sample's old version is hidden, the new one a new segment). Sampled every 5 s: the
# resident memory (VmRSS) of both servers; after each query round, the query server's own count of
# the bytes its catalogue holds (Stats: every table's values, embedding and index). Reported per window (default 60 s): errors, p50 and
# p99 of each kind of call (render: the server's time for the call, as textile-render prints it;
# query: textile-query-load's client latency), RSS; at the end the RSS growth after the first
# window, and the query server's growth net of its catalogue's own bytes (what the samples added
# hold; equal to the raw growth when --add 0). Exits 1 on any error, a growth over 10 % (render:
# RSS; query: net of the catalogue's bytes), a server not exiting 0 on SIGTERM, or a last-window
# p99 more than twice the first's. --query-wrapper runs the query server under CMD (a profiler:
# "heaptrack -o DIR/heaptrack"). Output: DIR/soak.json, DIR/soak.png, the raw logs.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${BUILD_DIR:-$ROOT/build}/bin
MINUTES=10 OUT=$ROOT/out/soak QUERY_C=2 RENDER_CLIENTS=2 INDEX_EVERY=30 ADD=2 WINDOW=60 WRAPPER= REINDEX=0
while (($#)); do
  case $1 in
    --minutes) MINUTES=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --query-concurrency) QUERY_C=$2; shift 2 ;;
    --render-clients) RENDER_CLIENTS=$2; shift 2 ;;
    --index-every) INDEX_EVERY=$2; shift 2 ;;
    --add) ADD=$2; shift 2 ;;
    --reindex) REINDEX=$2; ADD=0; shift 2 ;;
    --window) WINDOW=$2; shift 2 ;;
    --query-wrapper) WRAPPER=$2; shift 2 ;;
    -h|--help) sed -n '2,24p' "$0"; exit 0 ;;
    *) echo "soak: unknown argument '$1' (--help)" >&2; exit 2 ;;
  esac
done
for tool in textile-synth textile-index textile-query-server textile-query-load textile-render-server textile-render; do
  [[ -x $BIN/$tool ]] || { echo "soak: $BIN/$tool missing: build first (deploy/build.sh)" >&2; exit 2; }
done
rm -rf "$OUT"
mkdir -p "$OUT/logs" "$OUT/png"
PIDS=()
cleanup() { for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT

# A catalogue of 40 small samples (8 textiles x 5 rotations, 64 x 64, 4 lights); the first 12 are
# indexed before the servers start, the rest added while they run.
"$BIN/textile-synth" --out "$OUT/catalogue" --size 64 --classes 8 --rotations 0,20,45,70,90 --lights 4 \
  --seed 7 --quiet
MANIFEST=$OUT/catalogue/manifest.jsonl
TOTAL=$(wc -l < "$MANIFEST")
INDEXED=12
index_first() {  # index the manifest's first $1 entries (the ones already stored are skipped)
  head -n "$1" "$MANIFEST" > "$OUT/catalogue/part.jsonl"
  "$BIN/textile-index" --catalogue "$OUT/catalogue/part.jsonl" --root "$OUT/catalogue" --db "$OUT/store" \
    --threads 1 --progress-interval 60 >> "$OUT/logs/index.log" 2>&1
}
index_first $INDEXED
IDS=$(head -n $INDEXED "$MANIFEST" | sed 's/.*"id": *"\([^"]*\)".*/\1/' | paste -sd,)

start_server() {  # NAME ARGS...: starts it, waits for `listening on`, sets PORT and PID
  local name=$1; shift
  "$@" > "$OUT/logs/$name.out" 2> "$OUT/logs/$name.err" &
  PID=$!
  PIDS+=("$PID")
  for _ in $(seq 600); do
    if grep -q '^listening on ' "$OUT/logs/$name.out"; then
      PORT=$(sed -n 's/^listening on .*:\([0-9]*\)$/\1/p' "$OUT/logs/$name.out")
      return 0
    fi
    kill -0 "$PID" 2>/dev/null || { echo "soak: $name exited:" >&2; cat "$OUT/logs/$name.err" >&2; exit 1; }
    sleep 0.1
  done
  echo "soak: $name did not start" >&2; exit 1
}
# shellcheck disable=SC2086  # the wrapper is a command and its words
start_server query $WRAPPER "$BIN/textile-query-server" --db "$OUT/store" --listen 127.0.0.1:0 --catch-up-interval 2 \
  --secondary-dir "$OUT/secondary"
QUERY_PID=$PID QUERY=127.0.0.1:$PORT QUERY_WAIT=$PID
# Under a wrapper the server is its child: RSS and SIGTERM go to the server, the exit status
# comes through the wrapper.
[[ -n $WRAPPER ]] && QUERY_PID=$(pgrep -P "$PID" -f textile-query-server | head -1)
start_server render "$BIN/textile-render-server" --db "$OUT/store" --listen 127.0.0.1:0 --workers 1 --queue 8
RENDER_PID=$PID RENDER=127.0.0.1:$PORT
echo "soak: query server $QUERY (pid $QUERY_PID), render server $RENDER (pid $RENDER_PID), $INDEXED of $TOTAL samples stored, $MINUTES min"

T0=$(date +%s%N)
END=$(( $(date +%s) + ${MINUTES%.*} * 60 ))
[[ $MINUTES == *.* ]] && END=$(( $(date +%s) + $(awk "BEGIN { print int($MINUTES * 60) }") ))
now_ms() { echo $(( ($(date +%s%N) - T0) / 1000000 )); }

# Resident memory of both servers every 5 s: ms query_kB render_kB, then the query server's
# anonymous (heap, stacks) and file-backed (code, read-only data) parts.
( while (( $(date +%s) < END )); do
    echo "$(now_ms) $(awk '/VmRSS/ {print $2}' /proc/$QUERY_PID/status) $(awk '/VmRSS/ {print $2}' /proc/$RENDER_PID/status)" \
      "$(awk '/RssAnon|RssFile/ {printf "%s ", $2}' /proc/$QUERY_PID/status)"
    sleep 5
  done ) > "$OUT/rss.txt" &
PIDS+=($!)

# Query rounds: one JSON line each, stamped with the time it ended.
( while (( $(date +%s) < END )); do
    line=$("$BIN/textile-query-load" --server "$QUERY" --ids "$IDS" --searches 2000 --concurrency "$QUERY_C" \
      --method polarogram --data normal --deadline 30 --max-growth 100 --json 2>> "$OUT/logs/query_load.err" || true)
    echo "$(now_ms) ${line:-{\"errors\": -1\}}"
  done ) > "$OUT/query.txt" &
PIDS+=($!)

# Render clients: ms client_wall_ms exit_status server_ms per call.
GEOMETRIES=(plane sheet cylinder sphere torus teapot)
IFS=, read -r -a ID_LIST <<< "$IDS"
for c in $(seq "$RENDER_CLIENTS"); do
  ( while (( $(date +%s) < END )); do
      id=${ID_LIST[RANDOM % ${#ID_LIST[@]}]}
      geometry=${GEOMETRIES[RANDOM % ${#GEOMETRIES[@]}]}
      t=$(date +%s%N)
      rc=0
      line=$("$BIN/textile-render" --server "$RENDER" --id "$id" --geometry "$geometry" --size 128x128 \
        --camera "orbit:$((RANDOM % 8 * 45)),30,3.2" --timeout 30 --out "$OUT/png/client$c.png" \
        2>> "$OUT/logs/render_client.err") || rc=$?
      # the server's own time for the call (queue, maps, render, encode: "N ms in all")
      server_ms=$(sed -n 's/.*, \([0-9.]*\) ms in all.*/\1/p' <<< "$line")
      echo "$(now_ms) $(( ($(date +%s%N) - t) / 1000000 )) $rc ${server_ms:-nan}"
    done ) > "$OUT/render$c.txt" &
  PIDS+=($!)
done

# The indexer: ADD more samples every INDEX_EVERY seconds until the catalogue is stored.
while (( $(date +%s) < END )); do
  left=$(( END - $(date +%s) ))
  sleep $(( INDEX_EVERY < left ? INDEX_EVERY : left ))
  if (( ADD > 0 && INDEXED < TOTAL && $(date +%s) < END )); then
    INDEXED=$(( INDEXED + ADD > TOTAL ? TOTAL : INDEXED + ADD ))
    rc=0
    index_first $INDEXED || rc=$?
    echo "$(now_ms) $INDEXED $rc" >> "$OUT/index.txt"
    echo "soak: $(( ($(now_ms)) / 1000 )) s: textile-index -> $INDEXED samples (exit $rc)"
  elif (( REINDEX > 0 && $(date +%s) < END )); then
    head -n "$INDEXED" "$MANIFEST" | awk -v from="${NEXT_REINDEX:-0}" -v n="$REINDEX" -v total="$INDEXED" \
      '{ line[NR - 1] = $0 } END { for (i = 0; i < n; ++i) print line[(from + i) % total] }' > "$OUT/catalogue/reindex.jsonl"
    NEXT_REINDEX=$(( (${NEXT_REINDEX:-0} + REINDEX) % INDEXED ))
    rc=0
    "$BIN/textile-index" --catalogue "$OUT/catalogue/reindex.jsonl" --root "$OUT/catalogue" --db "$OUT/store" \
      --threads 1 --force --progress-interval 60 >> "$OUT/logs/index.log" 2>&1 || rc=$?
    echo "$(now_ms) $INDEXED $rc" >> "$OUT/index.txt"
    echo "soak: $(( ($(now_ms)) / 1000 )) s: textile-index re-indexed $REINDEX of the $INDEXED samples (exit $rc)"
  fi
done
wait "${PIDS[@]:2}" 2>/dev/null || true  # the load loops finish their last call
# The samples textile-index added while the server ran are searchable: the last one finds itself.
LAST_ID=$(sed -n "${INDEXED}p" "$MANIFEST" | sed 's/.*"id": *"\([^"]*\)".*/\1/')
FOUND=$("$BIN/textile-query" --server "$QUERY" --id "$LAST_ID" --k 1 --json 2>> "$OUT/logs/query_load.err" \
  | sed -n 's/.*"matches":\[{[^}]*"id":"\([^"]*\)".*/\1/p' || true)
echo "soak: the last sample added, $LAST_ID, searched on the query server: first match '${FOUND:-none}'"
[[ $FOUND == "$LAST_ID" ]] && CAUGHT_UP=1 || CAUGHT_UP=0

# The servers drain and exit 0 on SIGTERM.
kill -TERM "$QUERY_PID" "$RENDER_PID"
QUERY_RC=0 RENDER_RC=0
wait "$QUERY_WAIT" || QUERY_RC=$?
wait "$RENDER_PID" || RENDER_RC=$?
PIDS=()
touch "$OUT/index.txt"

STATUS=0
python3 - "$OUT" "$WINDOW" "$QUERY_RC" "$RENDER_RC" "$CAUGHT_UP" <<'EOF' || STATUS=$?
import glob, json, math, sys
out, window_s, query_rc, render_rc = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
caught_up = sys.argv[5] == "1"

def pct(values, p):
    v = sorted(values)
    return v[min(len(v) - 1, int(p * (len(v) - 1)))] if v else float("nan")

renders = []  # (s, server ms, rc, client wall ms)
for path in glob.glob(out + "/render*.txt"):
    for line in open(path):
        t, wall, rc, ms = line.split()
        renders.append((int(t) / 1000, float(ms), int(rc), float(wall)))
queries = []  # (s, round json)
for line in open(out + "/query.txt"):
    t, rest = line.split(" ", 1)
    queries.append((int(t) / 1000, json.loads(rest)))
# The query server's catalogue bytes (its Stats after each round: tables, embeddings, indexes) at
# time t, from the last round ended by then.
rounds = [(t, q["table_bytes"] / 1024, q["samples"]) for t, q in queries if "table_bytes" in q]
def catalogue_at(t):
    before = [r for r in rounds if r[0] <= t]
    return (before[-1] if before else rounds[0]) if rounds else (t, 0.0, 0)
index_runs = [tuple(map(int, l.split())) for l in open(out + "/index.txt")]  # (ms, stored, rc)
index_failures = sum(1 for x in index_runs if x[2] != 0)
stored = index_runs[-1][1] if index_runs else 12
rss = [tuple(map(float, l.split())) for l in open(out + "/rss.txt") if len(l.split()) >= 3]
end = max([r[0] for r in renders] + [q[0] for q in queries] + [r[0] / 1000 for r in rss])
windows = []
# Whole windows only (a last one shorter than half a window joins the one before).
for w in range(max(1, int(end / window_s + 0.5))):
    lo, hi = w * window_s, (w + 1) * window_s
    if (w + 2) * window_s > end + window_s / 2:
        hi = end + 1
    r = [x for x in renders if lo <= x[0] < hi]
    q = [x[1] for x in queries if lo <= x[0] < hi]
    m = [x for x in rss if lo <= x[0] / 1000 < hi]
    windows.append({
        "window_s": [lo, hi],
        "render_calls": len(r), "render_errors": sum(1 for x in r if x[2] != 0),
        "render_p50_ms": pct([x[1] for x in r if x[2] == 0], 0.5),
        "render_p99_ms": pct([x[1] for x in r if x[2] == 0], 0.99),
        "render_client_p50_ms": pct([x[3] for x in r], 0.5),
        "query_searches": sum(x.get("searches", 0) for x in q),
        "query_errors": sum(x["errors"] if x["errors"] >= 0 else 1 for x in q),
        # per round p50/p99 of textile-query-load (2000 searches); the window reports their median,
        # and the worst round's p99
        "query_p50_ms": pct([x["p50_ms"] for x in q if "p50_ms" in x], 0.5),
        "query_p99_ms": pct([x["p99_ms"] for x in q if "p99_ms" in x], 0.5),
        "query_worst_p99_ms": max([x["p99_ms"] for x in q if "p99_ms" in x], default=float("nan")),
        "query_rss_mb": m[-1][1] / 1024 if m else float("nan"),
        "render_rss_mb": m[-1][2] / 1024 if m else float("nan"),
        "query_catalogue_mb": catalogue_at(hi)[1] / 1024,
    })
# Growth after the first window (warm-up: loaded tables, caches filled, EGL contexts made).
warm = [x for x in rss if x[0] / 1000 >= window_s] or rss
growth = {name: (max(x[i] for x in warm) - warm[0][i]) / warm[0][i] for i, name in ((1, "query"), (2, "render"))}
# Its growth net of them: what samples added cost beyond their own bytes (the structures rebuilt
# at catch-up, the allocator).
net = [x[1] - catalogue_at(x[0] / 1000)[1] for x in warm]
growth["query_net_of_catalogue"] = (max(net) - net[0]) / warm[0][1]
catalogue = {"start_mb": catalogue_at(warm[0][0] / 1000)[1] / 1024, "end_mb": catalogue_at(end)[1] / 1024,
             "samples_start": catalogue_at(warm[0][0] / 1000)[2], "samples_end": catalogue_at(end)[2]}
errors = sum(w["render_errors"] + w["query_errors"] for w in windows) + index_failures
first, last = windows[0], windows[-1] if len(windows) > 1 else windows[0]
steady = all(last[k] <= 2 * first[k] for k in ("render_p99_ms", "query_p99_ms"))
split = [x for x in warm if len(x) >= 5]  # the query server's RssAnon, RssFile
if split:
    growth["query_anon_mb"] = (split[-1][3] - split[0][3]) / 1024
    growth["query_file_mb"] = (split[-1][4] - split[0][4]) / 1024
summary = {"duration_s": end, "windows": windows, "rss_growth": growth, "query_catalogue": catalogue,
           "rss_start_mb": {"query": warm[0][1] / 1024, "render": warm[0][2] / 1024},
           "rss_end_mb": {"query": warm[-1][1] / 1024, "render": warm[-1][2] / 1024},
           "load_average": open("/proc/loadavg").read().split()[:3], "errors": errors,
           "renders": len(renders), "searches": sum(w["query_searches"] for w in windows),
           "samples_stored_at_end": stored, "index_runs": len(index_runs),
           "index_failures": index_failures, "query_exit": query_rc, "render_exit": render_rc,
           "p99_steady": steady, "added_samples_searchable": caught_up}
json.dump(summary, open(out + "/soak.json", "w"), indent=1)
with open(out + "/soak.dat", "w") as f:
    for w in windows:
        f.write("%g %g %g %g %g %g\n" % (w["window_s"][1] / 60, w["render_p99_ms"], w["query_p99_ms"],
                                         w["query_rss_mb"], w["render_rss_mb"], w["query_catalogue_mb"]))
print("%-9s %8s %6s %9s %9s %9s %6s %9s %9s %9s %9s" % ("window", "renders", "errors", "r_p50_ms", "r_p99_ms",
      "searches", "errors", "q_p50_ms", "q_p99_ms", "q_rss_MB", "r_rss_MB"))
for w in windows:
    print("%3.0f-%3.0f s %8d %6d %9.1f %9.1f %9d %6d %9.2f %9.2f %9.1f %9.1f" % (
        w["window_s"][0], w["window_s"][1], w["render_calls"], w["render_errors"], w["render_p50_ms"],
        w["render_p99_ms"], w["query_searches"], w["query_errors"], w["query_p50_ms"], w["query_p99_ms"],
        w["query_rss_mb"], w["render_rss_mb"]))
print("soak: %.0f s, %d renders, %d searches, %d errors, samples stored %d (the last added searchable: %s); RSS growth after the first window: "
      "query %+.1f %% (%.1f -> %.1f MiB; net of its catalogue's own bytes, %.2f -> %.2f MiB for %d -> %d samples: %+.1f %%), "
      "render %+.1f %% (%.1f -> %.1f MiB); p99 steady: %s; servers exited %d and %d on SIGTERM; load average %s" % (
      end, len(renders), summary["searches"], errors, stored, "yes" if caught_up else "no", 100 * growth["query"],
      summary["rss_start_mb"]["query"], summary["rss_end_mb"]["query"], catalogue["start_mb"], catalogue["end_mb"],
      catalogue["samples_start"], catalogue["samples_end"], 100 * growth["query_net_of_catalogue"],
      100 * growth["render"], summary["rss_start_mb"]["render"], summary["rss_end_mb"]["render"],
      "yes" if steady else "no", query_rc, render_rc, " ".join(summary["load_average"])))
ok = (caught_up and errors == 0 and growth["query_net_of_catalogue"] <= 0.10 and growth["render"] <= 0.10
      and steady and query_rc == 0 and render_rc == 0)
sys.exit(0 if ok else 1)
EOF
gnuplot <<EOF || true
set terminal pngcairo size 900,600
set output "$OUT/soak.png"
set title "soak: p99 latency and memory per window"
set xlabel "minutes"
set ylabel "p99 ms"
set y2label "RSS MB"
set y2tics
set autoscale xfix
set offsets 0.3, 0.3, 0, 0
set key below
plot "$OUT/soak.dat" using 1:2 with linespoints title "render p99 (server time)", \
     "$OUT/soak.dat" using 1:3 with linespoints title "query p99 (median round)", \
     "$OUT/soak.dat" using 1:4 axes x1y2 with lines dashtype 2 title "query server RSS", \
     "$OUT/soak.dat" using 1:5 axes x1y2 with lines dashtype 3 title "render server RSS", \
     "$OUT/soak.dat" using 1:6 axes x1y2 with lines dashtype 4 title "query server's catalogue (tables, indexes)"
EOF
echo "soak: $OUT/soak.json, $OUT/soak.png"
exit $STATUS
