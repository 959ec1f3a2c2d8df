#!/usr/bin/env bash
# Usage: load-test.sh [BUILD_DIR] [SECONDS_PER_LEVEL]
# Load on loopback with wrk (Debian's package): `mannequin serve` with the
# shipped model and the built front end, then
#  1. POST /api/interpret (a whole figure, tests/load/figure.json) and GET /
#     (the page) with 1, 2, 8, 32 and 64 concurrent clients for
#     SECONDS_PER_LEVEL (default 15) each: throughput, p50/p99 latency, errors;
#  2. 10,000 interpretations in rounds of 10 s with 8 clients, the server's
#     resident memory (VmRSS) read after each round: flat within 10% after
#     the first round (the warm-up) or the script fails.
# Writes BUILD_DIR/load-report.md (the tables of docs/load.md).
set -uo pipefail
build="${1:-build}"
seconds="${2:-15}"
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="$build/bin/mannequin"
report="$build/load-report.md"
command -v wrk > /dev/null || { echo "load-test: wrk is missing; run bash scripts/install-deps.sh"; exit 2; }
[ -x "$bin" ] || { echo "load-test: $bin is missing; run make build"; exit 2; }
[ -f "$build/web/index.html" ] || echo "load-test: no front end in $build/web; GET / answers the 'not built' page"

out=$(mktemp)
"$bin" serve --port 0 --web "$build/web" > "$out" 2> "$out.err" &
pid=$!
trap 'kill $pid 2>/dev/null; rm -f "$out" "$out.err"' EXIT
for _ in $(seq 1 300); do [ -s "$out" ] && break; sleep 0.1; done
url=$(sed -n 's/^Listening on \(http[^ ]*\)$/\1/p' "$out")
[ -n "$url" ] || { echo "load-test: the server did not start: $(cat "$out.err")"; exit 1; }
echo "load-test: server $pid at $url"
export LOAD_BODY="$root/tests/load/figure.json"
failed=0

rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$pid/status"; }

# wrk_level PATH CLIENTS LUA: one table row from wrk's --latency output.
wrk_level() {
  local path="$1" clients="$2" lua="$3" threads=$(( $2 < 2 ? 1 : 2 ))
  local args=(-t "$threads" -c "$clients" -d "${seconds}s" --timeout 30s --latency)
  [ -n "$lua" ] && args+=(-s "$lua")
  local log
  log=$(wrk "${args[@]}" "${url%/}$path" 2>&1)
  local rps p50 p99 requests non2xx sockerr
  rps=$(echo "$log" | awk '/^Requests\/sec:/ {print $2}')
  requests=$(echo "$log" | awk '/requests in/ {print $1}')
  p50=$(echo "$log" | awk '$1 == "50%" {print $2}')
  p99=$(echo "$log" | awk '$1 == "99%" {print $2}')
  non2xx=$(echo "$log" | awk '/Non-2xx or 3xx responses:/ {print $5}')
  sockerr=$(echo "$log" | awk '/Socket errors:/ {print $4 $5 $6 $7 $8 $9 $10 $11}')
  local errors="${non2xx:-0}"
  [ -n "$sockerr" ] && errors="$errors; socket: $sockerr"
  if [ "${non2xx:-0}" != "0" ] || [ -n "$sockerr" ] || [ -z "$rps" ]; then
    failed=1
    echo "load-test: errors on $path with $clients clients:"; echo "$log"
  fi
  echo "| $path | $clients | $requests | $rps | $p50 | $p99 | $errors |" >> "$report"
  echo "load-test: $path, $clients client(s): $rps requests/s, p50 $p50, p99 $p99, errors $errors"
}

{
  echo "Machine: $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GB", $2/1048576}' /proc/meminfo), $(date -u +%Y-%m-%d)."
  echo "Server: \`mannequin serve\` (defaults: $(nproc) interpretations at once), model $(basename "$root/models/interpreter.pt")."
  echo
  echo "| route | clients | requests | requests/s | p50 | p99 | errors |"
  echo "|---|---|---|---|---|---|---|"
} > "$report"
for path in /api/interpret /; do
  for clients in 1 2 8 32 64; do
    lua=""
    [ "$path" = "/api/interpret" ] && lua="$root/tests/load/interpret.lua"
    wrk_level "$path" "$clients" "$lua"
  done
done

# Memory over 10,000 interpretations: rounds of 10 s with 8 clients until
# 10,000 are answered, the resident memory read after each round.
{
  echo
  echo "| interpretations | VmRSS (MB) |"
  echo "|---|---|"
  echo "| 0 | $(( $(rss_kb) / 1024 )) |"
} >> "$report"
rss=()
done_requests=0
while [ "$done_requests" -lt 10000 ]; do
  wrk -t 2 -c 8 -d 10s --timeout 30s -s "$root/tests/load/interpret.lua" "${url%/}/api/interpret" \
    > "$build/load-round.log" 2>&1
  if grep -q "Non-2xx\|Socket errors" "$build/load-round.log"; then
    failed=1
    echo "load-test: errors after $done_requests interpretations:"; cat "$build/load-round.log"
  fi
  n=$(awk '/requests in/ {print $1}' "$build/load-round.log")
  [ -n "$n" ] && [ "$n" -gt 0 ] || { failed=1; echo "load-test: no answers in a round"; break; }
  done_requests=$((done_requests + n))
  kb=$(rss_kb)
  rss+=("$kb")
  echo "| $done_requests | $((kb / 1024)) |" >> "$report"
  echo "load-test: $done_requests interpretations, VmRSS $((kb / 1024)) MB"
done
# Flat: after the warm-up round, the largest within 10% of the smallest.
min=${rss[1]}; max=${rss[1]}
for kb in "${rss[@]:1}"; do
  [ "$kb" -lt "$min" ] && min=$kb
  [ "$kb" -gt "$max" ] && max=$kb
done
growth=$(awk -v a="$min" -v b="$max" 'BEGIN {printf "%.1f", 100 * (b - a) / a}')
echo >> "$report"
echo "Resident memory after rounds 2-10: $((min / 1024)) to $((max / 1024)) MB ($growth% apart; limit 10%)." >> "$report"
if awk -v g="$growth" 'BEGIN {exit !(g > 10)}'; then
  failed=1
  echo "load-test: resident memory grew $growth% over 10,000 requests"
fi
kill -0 "$pid" 2>/dev/null || { failed=1; echo "load-test: the server died"; }
cat "$report"
echo "load-test: report in $report"
exit "$failed"
