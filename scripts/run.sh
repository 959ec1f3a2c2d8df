#!/usr/bin/env bash
# `make run`: the main job on the embedded defaults. Until the web app
# lands this poses the mannequin from a preset, exports it in every format
# and shows how to use the command-line tool.
set -euo pipefail
build_dir="${1:-build}"
bin="$build_dir/bin/mannequin"
out="out"
mkdir -p "$out"
for ext in glb bvh json png; do
  "$bin" pose --preset walk --export "$out/walk.$ext"
done
"$bin" presets --sheet "$out/presets.png" > /dev/null
cat <<TXT

The mannequin is posed mid-stride in $out/walk.glb (open it in Blender or any
glTF viewer), $out/walk.bvh, $out/walk.json and $out/walk.png; all presets are
drawn in $out/presets.png.

Try:
  $bin presets                                   # list the key poses
  $bin pose --preset sit_chair --export sit.glb  # pose and export (.glb .bvh .json .png)
  $bin pose --preset walk --mirror --shape shape.json --export walk.glb
  $bin --help                                    # every command
TXT
