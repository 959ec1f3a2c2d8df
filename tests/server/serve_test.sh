#!/usr/bin/env bash
# Usage: serve_test.sh path/to/mannequin path/to/model.pt
# `mannequin serve` as a user runs it: the one "Listening on" line, answers
# over HTTP, a clean exit on SIGTERM and SIGINT, clear errors for a port in
# use and a missing model.
set -u
bin="$1"
model="$2"
tmp=$(mktemp -d)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# start_server NAME ARGS...: runs serve in the background, waits for its
# first line of stdout; sets $pid and $port.
start_server() {
  local name="$1"; shift
  "$bin" serve --port 0 --model "$model" "$@" >"$tmp/$name.out" 2>"$tmp/$name.err" &
  pid=$!
  pids+=("$pid")
  port=""
  for _ in $(seq 1 600); do
    if [ -s "$tmp/$name.out" ]; then break; fi
    if ! kill -0 "$pid" 2>/dev/null; then break; fi
    sleep 0.1
  done
  sleep 0.2  # anything more it prints would be here by now
  local line
  line=$(head -n 1 "$tmp/$name.out")
  if [[ "$line" =~ ^Listening\ on\ http://127\.0\.0\.1:([0-9]+)/$ ]]; then
    port="${BASH_REMATCH[1]}"
  else
    fail "$name: first line is '$line', not 'Listening on http://127.0.0.1:PORT/' ($(cat "$tmp/$name.err"))"
  fi
  [ "$(wc -l < "$tmp/$name.out")" -eq 1 ] || fail "$name: stdout has more than the one line: $(cat "$tmp/$name.out")"
}

# http_get PORT PATH: the whole response, headers and body.
http_get() {
  exec 3<>"/dev/tcp/127.0.0.1/$1" || return 1
  printf 'GET %s HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n' "$2" >&3
  cat <&3
  exec 3<&-
}

# stop_with SIGNAL NAME: the server exits 0 within 5 s.
stop_with() {
  local signal="$1" name="$2" start=$SECONDS
  kill -s "$signal" "$pid"
  for _ in $(seq 1 50); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  if kill -0 "$pid" 2>/dev/null; then
    fail "$name: still running 5 s after SIG$signal"
    kill -9 "$pid"
  fi
  wait "$pid"
  local rc=$?
  [ "$rc" -eq 0 ] || fail "$name: exit code $rc after SIG$signal, not 0 ($(cat "$tmp/$name.err"))"
  [ $((SECONDS - start)) -le 5 ] || fail "$name: took $((SECONDS - start)) s to stop"
}

# A server without a front end: the API answers, / says how to build it.
start_server api --web "$tmp/no-web"
if [ -n "$port" ]; then
  http_get "$port" /api/health > "$tmp/health" || fail "cannot connect to port $port"
  head -n 1 "$tmp/health" | grep -q "200" || fail "/api/health: $(head -n 1 "$tmp/health")"
  grep -q '"status":"ok"' "$tmp/health" || fail "/api/health says: $(tail -n 1 "$tmp/health")"
  http_get "$port" / > "$tmp/index" || fail "cannot get /"
  grep -q "not built" "$tmp/index" || fail "/ without a front end does not say it is not built"
  grep -q "no front end" "$tmp/api.err" || fail "no note on stderr about the missing front end"

  # A second server on the same port fails and says why.
  if "$bin" serve --port "$port" --model "$model" --web "$tmp/no-web" >"$tmp/second.out" 2>"$tmp/second.err"; then
    fail "a second server started on port $port"
  fi
  grep -q "already in use" "$tmp/second.err" || fail "port in use: stderr says '$(cat "$tmp/second.err")'"
  [ -s "$tmp/second.out" ] && fail "the failed server printed '$(cat "$tmp/second.out")' on stdout"
  stop_with TERM api
fi

# A server with a front end serves its index.html at /, and stops on Ctrl+C.
mkdir -p "$tmp/web"
echo '<!doctype html><title>the mannequin app</title>' > "$tmp/web/index.html"
start_server web --web "$tmp/web"
if [ -n "$port" ]; then
  http_get "$port" / | grep -q "the mannequin app" || fail "/ does not serve the web dir's index.html"
  stop_with INT web
fi

# A missing model: a clear error, a non-zero exit, nothing on stdout.
if "$bin" serve --port 0 --model "$tmp/none.pt" >"$tmp/nomodel.out" 2>"$tmp/nomodel.err"; then
  fail "serve started without a model"
fi
grep -q "not found" "$tmp/nomodel.err" || fail "missing model: stderr says '$(cat "$tmp/nomodel.err")'"
[ -s "$tmp/nomodel.out" ] && fail "serve without a model printed '$(cat "$tmp/nomodel.out")'"

if [ "$failures" -gt 0 ]; then
  echo "$failures failure(s)"
  exit 1
fi
echo "serve: all checks passed"
