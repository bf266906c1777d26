#!/usr/bin/env bash
# wrk on GET /api/v1/jobs/{id}: veritas-server against bare_http_server answering the same bytes
# (bench/README-server.md). Builds nothing: give the build dir (default: build).
#
#   bench/http_compare.sh [BUILD_DIR]
#
# Environment: DURATION (wrk -d, default 10s), THREADS (wrk -t, 2), CONNECTIONS (wrk -c, 32),
# EXTRA=0 skips the logging variants (json to /dev/null, text to a file) after the main run.
#
# 1. starts veritas-server (2 io threads, 1 worker, json logs: stderr to a file in its data dir),
# 2. submits workplace-drawer-below (1 repetition, preset:elderly) and waits for it to finish,
# 3. fetches GET /api/v1/jobs/{id} once with curl and starts bare_http_server (2 threads) on
#    those bytes (status line, headers, body),
# 4. runs wrk against ours, bare, ours, bare, prints a table and ours / bare,
# 5. then (EXTRA=1) ours again with stderr to /dev/null and with --log-format text, to show what
#    the per-request log line costs.
set -euo pipefail

BUILD=${1:-build}
BIN=$(cd "$BUILD/bin" && pwd)
DURATION=${DURATION:-10s}
THREADS=${THREADS:-2}
CONNECTIONS=${CONNECTIONS:-32}
EXTRA=${EXTRA:-1}
KEY=bench-secret-key-1
for exe in veritas-server veritas-worker veritas-sim bare_http_server; do
  [[ -x "$BIN/$exe" ]] || { echo "http_compare.sh: $BIN/$exe is missing (build it first)" >&2; exit 2; }
done
command -v wrk >/dev/null || { echo "http_compare.sh: wrk is not installed" >&2; exit 2; }

DATA=$(mktemp -d)
WORK=$(mktemp -d)
SERVER_PID=""
BARE_PID=""
cleanup() {
  [[ -n "$SERVER_PID" ]] && kill "$SERVER_PID" 2>/dev/null && wait "$SERVER_PID" 2>/dev/null || true
  [[ -n "$BARE_PID" ]] && kill "$BARE_PID" 2>/dev/null && wait "$BARE_PID" 2>/dev/null || true
  rm -rf "$DATA" "$WORK"
}
trap cleanup EXIT

# start_ours LOG_FORMAT STDERR_TARGET
start_ours() {
  rm -f "$DATA/port"
  "$BIN/veritas-server" --listen 127.0.0.1:0 --data-dir "$DATA" --workers 1 --api-key "bench:$KEY" \
    --io-threads 2 --rate-limit 1000000 --log-format "$1" >"$WORK/server.stdout" 2>"$2" &
  SERVER_PID=$!
  for _ in $(seq 1 600); do
    [[ -s "$DATA/port" ]] && break
    kill -0 "$SERVER_PID" 2>/dev/null || { echo "veritas-server exited at start" >&2; cat "$WORK/server.stdout" >&2; exit 1; }
    sleep 0.05
  done
  PORT=$(cat "$DATA/port")
  for _ in $(seq 1 600); do
    [[ "$(curl -s -o /dev/null -w '%{http_code}' "http://127.0.0.1:$PORT/readyz")" == 200 ]] && return 0
    sleep 0.05
  done
  echo "veritas-server did not become ready" >&2
  exit 1
}
stop_ours() {
  kill "$SERVER_PID" && wait "$SERVER_PID" 2>/dev/null || true
  SERVER_PID=""
}

start_ours json "$DATA/server.log"
OURS_PORT=$PORT
AUTH="Authorization: Bearer $KEY"

# The job: small, and finished before the measurement.
"$BIN/veritas-sim" example workplace-drawer-below |
  jq '.params.repetitions = 1 | .user_models = ["preset:elderly"]' >"$WORK/job.json"
JOB=$(curl -sf -H "$AUTH" -H 'Content-Type: application/json' --data-binary @"$WORK/job.json" \
  "http://127.0.0.1:$OURS_PORT/api/v1/jobs" | jq -r .id)
for _ in $(seq 1 1200); do
  STATUS=$(curl -sf -H "$AUTH" "http://127.0.0.1:$OURS_PORT/api/v1/jobs/$JOB" | jq -r .status)
  [[ "$STATUS" == succeeded || "$STATUS" == failed || "$STATUS" == cancelled ]] && break
  sleep 0.1
done
echo "job $JOB: $STATUS"
TARGET="/api/v1/jobs/$JOB"

# Our answer, byte for byte, for the bare server.
curl -s -i --http1.1 -H "$AUTH" "http://127.0.0.1:$OURS_PORT$TARGET" >"$WORK/answer.http"
"$BIN/bare_http_server" --response "$WORK/answer.http" --listen 127.0.0.1:0 --threads 2 --port-file "$WORK/bare.port" \
  >"$WORK/bare.stdout" 2>&1 &
BARE_PID=$!
for _ in $(seq 1 200); do [[ -s "$WORK/bare.port" ]] && break; sleep 0.05; done
BARE_PORT=$(cat "$WORK/bare.port")
curl -s -i --http1.1 -H "$AUTH" "http://127.0.0.1:$BARE_PORT$TARGET" >"$WORK/bare.http"
# The same bytes but for the request id (a new one per request in ours).
if diff <(grep -vi '^x-request-id' "$WORK/answer.http") <(grep -vi '^x-request-id' "$WORK/bare.http") >/dev/null; then
  SAME="identical (but X-Request-Id)"
else
  SAME="DIFFERENT"
  diff <(cat -A "$WORK/answer.http") <(cat -A "$WORK/bare.http") >&2 || true
fi
echo "answer: $(head -1 "$WORK/answer.http" | tr -d '\r'), $(wc -c <"$WORK/answer.http") bytes with headers; bare server's answer: $SAME"
echo

ROWS="$WORK/rows"
: >"$ROWS"
# measure NAME PORT -> appends a row to $ROWS; prints req/s
measure() {
  local name=$1 port=$2 out="$WORK/wrk.$#.$RANDOM"
  wrk -t"$THREADS" -c"$CONNECTIONS" -d"$DURATION" -H "$AUTH" "http://127.0.0.1:$port$TARGET" >"$out" 2>&1
  local rps lat non2xx errors
  rps=$(awk '/^Requests\/sec:/ {print $2}' "$out")
  lat=$(awk '$1 == "Latency" {print $2}' "$out")
  non2xx=$(awk '/Non-2xx/ {print $NF}' "$out")
  errors=$(grep -o 'Socket errors:.*' "$out" || true)
  printf '| %-44s | %10s | %9s | %6s | %s |\n' "$name" "$rps" "$lat" "${non2xx:-0}" "${errors:-none}" >>"$ROWS"
  echo "$rps"
}

echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "wrk -t$THREADS -c$CONNECTIONS -d$DURATION -H '$AUTH' http://127.0.0.1:PORT$TARGET"
O1=$(measure "ours (json log, stderr to a file)" "$OURS_PORT")
B1=$(measure "bare Beast server" "$BARE_PORT")
O2=$(measure "ours (json log, stderr to a file)" "$OURS_PORT")
B2=$(measure "bare Beast server" "$BARE_PORT")
LOG_LINES=$(grep -c '"msg":"request"' "$DATA/server.log" || true)
LOG_BYTES=$(wc -c <"$DATA/server.log")

if [[ "$EXTRA" == 1 ]]; then
  stop_ours
  start_ours json /dev/null
  O3=$(measure "ours (json log, stderr to /dev/null)" "$PORT")
  stop_ours
  start_ours text "$DATA/server.text.log"
  O4=$(measure "ours (text log, stderr to a file)" "$PORT")
fi

echo
printf '| %-44s | %10s | %9s | %6s | %s |\n' "server" "req/s" "latency" "non2xx" "socket errors"
printf '|%s|%s|%s|%s|%s|\n' "$(printf -- '-%.0s' {1..46})" "------------" "-----------" "--------" "---------------"
cat "$ROWS"
echo
awk -v o1="$O1" -v o2="$O2" -v b1="$B1" -v b2="$B2" 'BEGIN {
  o = (o1 + o2) / 2; b = (b1 + b2) / 2;
  printf "ours %.0f req/s, bare %.0f req/s (means of 2): ratio ours / bare = %.2f (goal >= 0.6: %s)\n", o, b, o / b, (o / b >= 0.6 ? "met" : "NOT met") }'
if [[ "$EXTRA" == 1 ]]; then
  awk -v o1="$O1" -v o2="$O2" -v o3="$O3" -v o4="$O4" -v b1="$B1" -v b2="$B2" 'BEGIN {
    b = (b1 + b2) / 2;
    printf "json to /dev/null: %.0f req/s (ratio %.2f); text log to a file: %.0f req/s (ratio %.2f)\n", o3, o3 / b, o4, o4 / b }'
fi
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "the json log of the main run: $LOG_LINES request lines, $LOG_BYTES bytes ($(awk -v b="$LOG_BYTES" -v n="$LOG_LINES" 'BEGIN { if (n > 0) printf "%.0f", b / n; else print "-" }') bytes per line)"
