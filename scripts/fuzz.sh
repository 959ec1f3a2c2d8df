#!/usr/bin/env bash
# Usage: fuzz.sh BUILD_DIR SECONDS [TARGET...]
# Runs each libFuzzer target of BUILD_DIR (built with -DMANNEQUIN_FUZZ=ON)
# for SECONDS, as many at once as there are cores, from the seed corpus in
# tests/fuzz/corpus/<target>/ (new inputs go to BUILD_DIR/fuzz-corpus/, the
# seeds are never written). Any crash, leak, hang (10 s per input) or
# out-of-memory (2 GB) is saved under BUILD_DIR/fuzz-findings/<target>/:
# add it to tests/fuzz/regressions/<target>/ once fixed. Writes
# BUILD_DIR/fuzz-summary.md (exec counts for docs/fuzzing.md) and exits
# non-zero if anything was found.
set -uo pipefail
build="$1"
seconds="$2"
shift 2
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(svg sketch_json pose_json api_bodies)
root="$(cd "$(dirname "$0")/.." && pwd)"
jobs="${FUZZ_JOBS:-$(nproc)}"

dict_for() {
  case "$1" in
    svg) echo "$root/tests/fuzz/dict/svg.dict" ;;
    *) echo "$root/tests/fuzz/dict/json.dict" ;;
  esac
}

run_one() {
  local t="$1"
  local exe="$build/bin/fuzz_$t"
  mkdir -p "$build/fuzz-corpus/$t" "$build/fuzz-findings/$t"
  if [ ! -x "$exe" ]; then
    echo "fuzz: $exe is missing; build with make fuzz" > "$build/fuzz-$t.log"
    return 1
  fi
  # -max_len: bigger than every seed, so whole figures can be mutated.
  "$exe" "$build/fuzz-corpus/$t" "$root/tests/fuzz/corpus/$t" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=131072 \
    -dict="$(dict_for "$t")" -print_final_stats=1 \
    -artifact_prefix="$build/fuzz-findings/$t/" > "$build/fuzz-$t.log" 2>&1
}

start=$SECONDS
total=$(( (${#targets[@]} + jobs - 1) / jobs * seconds ))
echo "fuzz: ${#targets[@]} target(s), $seconds s each, $jobs at a time (about $total s)"
pids=()
names=()
for t in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do
    sleep 5
    elapsed=$((SECONDS - start))
    if [ $((elapsed % 60)) -lt 5 ]; then
      echo "fuzz: ${elapsed} s of about $total s, ETA $((total > elapsed ? total - elapsed : 0)) s"
    fi
  done
  echo "fuzz: starting $t"
  run_one "$t" &
  pids+=($!)
  names+=("$t")
done
while [ "$(jobs -rp | wc -l)" -gt 0 ]; do
  sleep 30
  elapsed=$((SECONDS - start))
  echo "fuzz: ${elapsed} s of about $total s, ETA $((total > elapsed ? total - elapsed : 0)) s"
done

summary="$build/fuzz-summary.md"
found=0
{
  echo "| target | seconds | executions | per second | coverage (edges) | corpus | peak RSS (MB) | findings |"
  echo "|---|---|---|---|---|---|---|---|"
} > "$summary"
for i in "${!names[@]}"; do
  t="${names[$i]}"
  wait "${pids[$i]}"
  rc=$?
  log="$build/fuzz-$t.log"
  execs=$(awk '/^stat::number_of_executed_units:/ {print $2}' "$log")
  rate=$(awk '/^stat::average_exec_per_sec:/ {print $2}' "$log")
  rss=$(awk '/^stat::peak_rss_mb:/ {print $2}' "$log")
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1 | awk '{print $2}')
  corpus=$(find "$build/fuzz-corpus/$t" -type f | wc -l)
  findings=$(find "$build/fuzz-findings/$t" -type f | wc -l)
  if [ "$rc" -ne 0 ] || [ "$findings" -gt 0 ]; then
    found=1
    echo "fuzz: $t FOUND something (exit $rc); see $log and $build/fuzz-findings/$t/"
    grep -m 3 -E "ERROR|SUMMARY|invariant|deadly" "$log"
  fi
  echo "| $t | $seconds | ${execs:-?} | ${rate:-?} | ${cov:-?} | $corpus | ${rss:-?} | $findings |" >> "$summary"
done
cat "$summary"
echo "fuzz: summary in $summary"
exit "$found"
