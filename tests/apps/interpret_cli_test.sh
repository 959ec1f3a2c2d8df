#!/usr/bin/env bash
# Usage: interpret_cli_test.sh path/to/mannequin
# `mannequin infer`, `eval` and `train` run as a user runs them, with the
# shipped model: the pose JSON of each readable file, a clear error for each
# unreadable one (the others still written, non-zero exit at the end),
# scans as PNG, eval's options, and a tiny training run resumed.
set -u
bin="$1"
source "$(dirname "$0")/cli_lib.sh"

"$bin" synth --count 3 --out "$tmp/sk" --seed 5 --raster >/dev/null 2>&1 || fail "synth"
cp "$tmp/sk/00000.svg" "$tmp/a.svg"
# A stick-and-cylinder figure drawn by hand as sketch JSON (docs/sketch-formats.md).
cat > "$tmp/b.json" <<'JSON'
{"width": 400, "height": 600, "strokes": [
 {"points": [[200,40],[222,50],[230,75],[222,100],[200,110],[178,100],[170,75],[178,50],[200,40]]},
 {"points": [[165,130],[160,300]]}, {"points": [[235,130],[240,300]]},
 {"points": [[165,130],[235,130]]}, {"points": [[160,300],[240,300]]},
 {"points": [[165,135],[120,220],[100,300]]}, {"points": [[235,135],[280,220],[300,300]]},
 {"points": [[175,300],[165,430],[160,560]]}, {"points": [[225,300],[235,430],[240,560]]},
 {"points": [[185,300],[180,430],[178,560]]}, {"points": [[215,300],[222,430],[225,560]]}]}
JSON
cp "$tmp/sk/00002.png" "$tmp/c.png"  # the normalised raster: a clean scan
echo '<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100"></svg>' > "$tmp/empty.svg"
echo 'not a drawing' > "$tmp/junk.svg"

"$bin" infer --out "$tmp/out" --glb "$tmp/a.svg" "$tmp/empty.svg" "$tmp/b.json" "$tmp/junk.svg" "$tmp/c.png" \
  >"$tmp/infer.out" 2>"$tmp/infer.err"
rc=$?
[ "$rc" -ne 0 ] || fail "infer with unreadable files exited 0"
grep -q "empty.svg" "$tmp/infer.err" || fail "no error names empty.svg: $(cat "$tmp/infer.err")"
grep -q "junk.svg" "$tmp/infer.err" || fail "no error names junk.svg: $(cat "$tmp/infer.err")"
grep -q "2 of 5 files failed" "$tmp/infer.err" || fail "no failure count: $(cat "$tmp/infer.err")"
for stem in a b c; do
  f="$tmp/out/$stem.json"
  [ -s "$f" ] || { fail "infer did not write $stem.json"; continue; }
  [ -s "$tmp/out/$stem.glb" ] || fail "infer --glb did not write $stem.glb"
  grep -q '"mannequin-pose/1"' "$f" || fail "$stem.json has no format tag"
  grep -q '"frame": *"camera"' "$f" || fail "$stem.json is not in the camera frame"
  for key in position image alternatives timing_ms global_orient body_pose shape; do
    grep -q "\"$key\"" "$f" || fail "$stem.json has no $key"
  done
  [ "$(grep -c '"position"' "$f")" -ge 24 ] || fail "$stem.json has fewer than 24 joint positions"
  grep -q "whole figure facing" "$f" || fail "$stem.json does not offer the figure turned around"
done
[ ! -e "$tmp/out/empty.json" ] || fail "infer wrote a pose for an empty sketch"

"$bin" eval --count 4 --input scan --style training >"$tmp/eval.out" 2>&1 || fail "eval --input scan --style training: $(cat "$tmp/eval.out")"
grep -q "training style split: 4 sketches" "$tmp/eval.out" || fail "eval did not say its split: $(head -3 "$tmp/eval.out")"
grep -q "PA-MPJPE 12 limbs" "$tmp/eval.out" || fail "eval printed no table"
grep -q "with the true depth put in" "$tmp/eval.out" || fail "eval printed no error split"
if "$bin" eval --count 2 --input photo >"$tmp/x" 2>&1; then fail "eval --input photo accepted"; fi
grep -q "input" "$tmp/x" || fail "eval --input photo: error does not name the option"
# With no alternatives offered, one click cannot beat the answer.
"$bin" eval --count 3 --alternatives 0 >"$tmp/x" 2>&1 || fail "eval --alternatives 0: $(cat "$tmp/x")"
grep -q "an alternative is better for 0% of sketches" "$tmp/x" || fail "eval --alternatives 0: $(grep best "$tmp/x")"
if "$bin" eval --count 2 --alternatives 9 >"$tmp/x" 2>&1; then fail "eval --alternatives 9 accepted"; fi
grep -q "alternatives" "$tmp/x" || fail "eval --alternatives 9: error does not name the option: $(cat "$tmp/x")"
if "$bin" eval --count 2 --prior-weight=-1 >"$tmp/x" 2>&1; then fail "eval --prior-weight=-1 accepted"; fi
grep -q "prior-weight" "$tmp/x" || fail "eval --prior-weight=-1: error does not name the option: $(cat "$tmp/x")"
# Paired comparison against an earlier record of the same split: the same
# model reads every sketch alike, so it differs from itself by nothing.
"$bin" eval --count 3 --json "$tmp/base.json" >"$tmp/x" 2>&1 || fail "eval --json: $(cat "$tmp/x")"
grep -q '"split"' "$tmp/base.json" || fail "eval --json records no split"
"$bin" eval --count 3 --baseline "$tmp/base.json" --json "$tmp/again.json" >"$tmp/x" 2>&1 ||
  fail "eval --baseline: $(cat "$tmp/x")"
grep -q "PA-MPJPE 12 limbs: +0.00 mm (SE 0.00), lower on 0% of 3 sketches" "$tmp/x" ||
  fail "eval --baseline against itself: $(grep -A3 against "$tmp/x")"
grep -q '"paired_against"' "$tmp/again.json" || fail "eval --baseline --json records no paired difference"
"$bin" eval --count 3 --no-pose-refiner --baseline "$tmp/base.json" >"$tmp/x" 2>&1 ||
  fail "eval --no-pose-refiner --baseline: $(cat "$tmp/x")"
grep -q "PA-MPJPE 12 limbs: [+-][0-9.]* mm (SE [0-9.]*), lower on [0-9]*% of 3 sketches" "$tmp/x" ||
  fail "eval --baseline printed no difference: $(cat "$tmp/x")"
if grep -q "PA-MPJPE 12 limbs: +0.00 mm (SE 0.00)" "$tmp/x"; then fail "the refiner changed nothing on 3 sketches"; fi
if "$bin" eval --count 3 --seed 5 --baseline "$tmp/base.json" >"$tmp/x" 2>&1; then
  fail "eval --baseline of another split accepted"
fi
grep -q "another split.*seed" "$tmp/x" || fail "eval --baseline of another split: error does not say why: $(cat "$tmp/x")"
if grep -q "| Chamfer" "$tmp/x"; then fail "eval --baseline of another split evaluated before refusing"; fi

cat > "$tmp/tiny.json" <<JSON
{"name": "tiny", "steps": 2, "batch": 2, "warmup_steps": 1, "checkpoint_every": 1, "log_every": 1, "threads": 1,
 "run_dir": "$tmp/run", "model_out": "$tmp/tiny.pt",
 "network": {"raster_size": 64, "widths": [8, 16, 24, 32], "lifter_hidden": 32, "depth_signs": true}}
JSON
"$bin" train --config "$tmp/tiny.json" >"$tmp/train.out" 2>&1 || fail "train: $(tail -3 "$tmp/train.out")"
grep -q "step 2/2 .*samples/s .*ETA" "$tmp/train.out" || fail "train printed no progress line: $(cat "$tmp/train.out")"
[ -s "$tmp/tiny.pt" ] && [ -s "$tmp/run/curve.png" ] || fail "train wrote no model or curve"
"$bin" train --config "$tmp/tiny.json" --resume --steps 3 >"$tmp/resume.out" 2>&1 || fail "train --resume"
grep -q "resuming tiny at step 2" "$tmp/resume.out" || fail "train --resume did not resume: $(cat "$tmp/resume.out")"
if "$bin" train --config "$tmp/tiny.json" >"$tmp/x" 2>&1; then fail "a fresh run over an existing one was accepted"; fi
grep -q "already holds a run at step 3: add --resume" "$tmp/x" || fail "fresh run over an old one: $(cat "$tmp/x")"
if "$bin" train --config "$tmp/tiny.json" --steps 0 >"$tmp/x" 2>&1; then fail "train --steps 0 accepted"; fi
"$bin" infer --model "$tmp/tiny.pt" --out "$tmp/out2" "$tmp/a.svg" >/dev/null 2>&1 || fail "infer with the tiny model"
echo '{"steps": "many"}' > "$tmp/bad.json"
if "$bin" train --config "$tmp/bad.json" >"$tmp/x" 2>&1; then fail "train accepted steps: many"; fi
grep -q '"steps" has the wrong type' "$tmp/x" || fail "bad train config: error does not name the field: $(cat "$tmp/x")"

if [ "$failures" -gt 0 ]; then
  echo "$failures interpreter CLI check(s) failed"
  exit 1
fi
echo "all interpreter CLI checks passed"
