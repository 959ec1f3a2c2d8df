#!/usr/bin/env bash
# Usage: cli_test.sh path/to/mannequin
# Checks the commands' outputs and that bad input gives a clear message and a non-zero exit.
set -u
bin="$1"
source "$(dirname "$0")/cli_lib.sh"

"$bin" --help >/dev/null || fail "--help"
"$bin" presets > "$tmp/presets" || fail "presets"
for name in t_pose stand walk run sit_chair kneel; do
  grep -qx "$name" "$tmp/presets" || fail "presets does not list $name"
done
[ "$(sort "$tmp/presets" | uniq | wc -l)" -eq "$(wc -l < "$tmp/presets")" ] || fail "duplicate preset names"

"$bin" pose --preset walk --export "$tmp/walk.json" 2>/dev/null || fail "pose --export json"
grep -q '"mannequin-pose/1"' "$tmp/walk.json" || fail "walk.json has no format tag"
"$bin" pose --preset walk --mirror --export "$tmp/walk_m.json" 2>/dev/null || fail "pose --mirror"
cmp -s "$tmp/walk.json" "$tmp/walk_m.json" && fail "--mirror changed nothing"
"$bin" pose --preset stand --export "$tmp/stand.png" 2>/dev/null || fail "pose --export png"
[ -s "$tmp/stand.png" ] || fail "stand.png is empty"
for ext in glb bvh; do
  "$bin" pose --preset walk --export "$tmp/walk.$ext" 2>/dev/null || fail "pose --export $ext"
  [ -s "$tmp/walk.$ext" ] || fail "walk.$ext is empty"
done
echo '{"stature": 1.6, "girth": 1.2}' > "$tmp/shape.json"
"$bin" pose --preset stand --shape "$tmp/shape.json" --export "$tmp/short.json" 2>/dev/null || fail "--shape"
grep -q '1.6' "$tmp/short.json" || fail "shape not applied"

expect_error "unknown preset" pose --preset moonwalk --export "$tmp/x.json"
expect_error "writable" pose --preset walk --export /nonexistent/dir/x.json
expect_error ".glb, .bvh" pose --preset walk --export "$tmp/x.obj"
echo '{"stature": "tall"' > "$tmp/bad_shape.json"
expect_error "not valid JSON" pose --preset walk --shape "$tmp/bad_shape.json" --export "$tmp/x.json"
echo '{"stature": 9}' > "$tmp/big_shape.json"
expect_error "stature" pose --preset walk --shape "$tmp/big_shape.json" --export "$tmp/x.json"
expect_error "no such file" pose --preset walk --shape "$tmp/none.json" --export "$tmp/x.json"
expect_error "required" pose --export "$tmp/x.json"

# A key pose being authored: posed from its file, refused outside the joint limits.
echo '{"name": "my_point", "joints": {"right_shoulder": {"flexion": 80}, "right_elbow": {"flexion": 10}}}' \
  > "$tmp/my_point.json"
"$bin" pose --file "$tmp/my_point.json" --export "$tmp/my_point.json.png" 2> "$tmp/my_point.err" || fail "pose --file"
[ -s "$tmp/my_point.json.png" ] || fail "pose --file wrote no picture"
grep -q "warning" "$tmp/my_point.err" && fail "pose --file warned about a pose whose parts do not touch"
# The library's hands_behind_head touches the head: a warning that names the parts, and the picture anyway.
hbh="$(dirname "$0")/../../data/poses/hands_behind_head.json"
"$bin" pose --file "$hbh" --export "$tmp/hbh.png" 2> "$tmp/hbh.err" || fail "pose --file with touching parts"
[ -s "$tmp/hbh.png" ] || fail "pose --file with touching parts wrote no picture"
grep -q "overlap deeply (.*head" "$tmp/hbh.err" \
  || fail "the overlap warning does not name the head: $(cat "$tmp/hbh.err")"
echo '{"name": "bent_back", "joints": {"left_knee": {"flexion": -40}}}' > "$tmp/bent_back.json"
expect_error "left_knee" pose --file "$tmp/bent_back.json" --export "$tmp/x.png"
echo '{"name": "red_walk", "colour": "red"}' > "$tmp/red_walk.json"
expect_error "unknown key" pose --file "$tmp/red_walk.json" --export "$tmp/x.png"
expect_error "not valid JSON" pose --file "$tmp/bad_shape.json" --export "$tmp/x.png"
expect_error "excludes" pose --preset walk --file "$tmp/my_point.json" --export "$tmp/x.png"

if [ "$failures" -gt 0 ]; then
  echo "$failures CLI check(s) failed"
  exit 1
fi
echo "all CLI checks passed"
