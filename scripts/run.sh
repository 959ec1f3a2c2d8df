#!/usr/bin/env bash
# `make run`: starts the web app, `mannequin serve` with the shipped model and
# the built front end, and prints the address to open. Ctrl+C stops it.
# HOST and PORT override the address (default 127.0.0.1:8080):
#   PORT=9000 make run          HOST=0.0.0.0 make run   (reachable from other machines)
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${1:-build}"
case "$build_dir" in /*) ;; *) build_dir="$root/$build_dir" ;; esac
host="${HOST:-127.0.0.1}"
port="${PORT:-8080}"

"$build_dir/bin/mannequin" serve --host "$host" --port "$port" \
  --model "$root/models/interpreter.pt" --web "$build_dir/web"
status=$?
if [ "$status" -ne 0 ] && [[ "$port" =~ ^[0-9]+$ ]]; then
  echo "make run: the server stopped with status $status; if the port is taken, try PORT=$((port + 1)) make run" >&2
fi
exit "$status"
