#!/usr/bin/env bash
# `make bench`: runs every Google Benchmark suite; copy the figures into
# docs/benchmarks.md with the machine and the date.
set -euo pipefail
build_dir="${1:-build}"
echo "machine: $(nproc) cores, $(uname -m), $(. /etc/os-release && echo "$PRETTY_NAME"); date: $(date -u +%F)"
for b in "$build_dir"/bench/*_benchmark; do
  [ -x "$b" ] || continue
  echo "== $(basename "$b")"
  "$b" --benchmark_counters_tabular=true
done
for js in bench/*/*.mjs; do
  [ -f "$js" ] || continue
  echo "== $js"
  node "$js" "$build_dir/wasm"
done
