#!/usr/bin/env bash
# Builds the web front end (web/: TypeScript, three.js, Vite) into OUT, with
# the WebAssembly kinematics bundled in:
#
#   1. `npm ci` in web/ when web/node_modules is missing or older than the lock
#   2. copies the wasm build (WASM_DIR, default: OUT/../wasm, made by
#      scripts/build-wasm.sh) into web/src/wasm/
#   3. type-checks (tsc --noEmit) and runs `vite build --outDir OUT`
#
# Usage: bash scripts/build-web.sh OUT [WASM_DIR]   (`make build` runs it
# with OUT = build/web). Does nothing when OUT is newer than every input.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:?usage: build-web.sh OUT_DIR [WASM_DIR]}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
wasm_dir="${2:-$(dirname "$out")/wasm}"
web="$root/web"

if ! command -v npm > /dev/null; then
  echo "build-web: npm not found; run scripts/install-deps.sh" >&2
  exit 1
fi
if [ ! -f "$wasm_dir/mannequin_kinematics_wasm.wasm" ]; then
  echo "build-web: no wasm build in $wasm_dir; run scripts/build-wasm.sh $wasm_dir first" >&2
  exit 1
fi

if [ ! -d "$web/node_modules" ] || [ "$web/package-lock.json" -nt "$web/node_modules" ]; then
  echo "build-web: npm ci in web/"
  (cd "$web" && npm ci --no-audit --no-fund --loglevel=error)
  touch "$web/node_modules"
fi

# The wasm module and its typed wrapper, bundled by Vite from src/wasm/.
mkdir -p "$web/src/wasm"
for f in mannequin_kinematics.mjs mannequin_kinematics.d.ts mannequin_kinematics_wasm.mjs mannequin_kinematics_wasm.wasm; do
  if ! cmp -s "$wasm_dir/$f" "$web/src/wasm/$f"; then cp "$wasm_dir/$f" "$web/src/wasm/$f"; fi
done

stamp="$out/.build-stamp"
if [ -f "$stamp" ] && [ -f "$out/index.html" ]; then
  newer="$(find "$web/index.html" "$web/src" "$web/package.json" "$web/package-lock.json" \
    "$web/vite.config.ts" "$web/tsconfig.json" "$root/scripts/build-web.sh" -newer "$stamp" -print -quit)"
  if [ -z "$newer" ]; then
    exit 0
  fi
fi

cd "$web"
./node_modules/.bin/tsc --noEmit -p tsconfig.json
MANNEQUIN_WEB_OUT="$out" ./node_modules/.bin/vite build --outDir "$out" --emptyOutDir --logLevel warn
touch "$stamp"
echo "build-web: built the web app into $out"
