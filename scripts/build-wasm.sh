#!/usr/bin/env bash
# Builds the WebAssembly module of the body model and the IK solver with
# Debian's emscripten (em++), and puts it with its JavaScript API into OUT:
#
#   OUT/mannequin_kinematics_wasm.{mjs,wasm}  the emscripten module (ES module)
#   OUT/mannequin_kinematics.{mjs,d.ts}       the typed JS API (import this one)
#   OUT/demo.html                             drag-a-hand test page
#
# Usage: bash scripts/build-wasm.sh [OUT]   (default build/wasm; `make build`
# calls it). Idempotent: objects are rebuilt only when their source or a
# header is newer, the link only when an object is, and the JS files are
# copied only when they changed, so a second run does nothing.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
script="$root/scripts/build-wasm.sh"
out="${1:-build/wasm}"
mkdir -p "$out/obj"
out="$(cd "$out" && pwd)"
cd "$root"

sources=(
  src/core/error.cpp
  src/body/skeleton.cpp src/body/shape.cpp src/body/pose.cpp
  src/body/forward_kinematics.cpp src/body/joint_limits.cpp
  src/kinematics/ik_goal.cpp src/kinematics/ik_jacobian.cpp
  src/kinematics/ik_solver.cpp src/kinematics/pose_handles.cpp
  wasm/mannequin_kinematics_wasm.cpp
)
copied=(wasm/mannequin_kinematics.mjs wasm/mannequin_kinematics.d.ts wasm/demo.html)
module="$out/mannequin_kinematics_wasm.mjs"

if ! command -v em++ > /dev/null; then
  echo "build-wasm: em++ not found; install Debian's emscripten (scripts/install-deps.sh)" >&2
  exit 1
fi
# Debian's emscripten runs its JS tools with the system Node, which needs
# the Debian-packaged node modules on its path.
export NODE_PATH="${NODE_PATH:-/usr/share/nodejs}"

# Through ccache, as the CMake build is (CCACHE_DISABLE=1 turns it off):
# emcc runs its clang under the wrapper, so a fresh clone recompiles from
# the cache (about 90 s to 20 s, the link being the rest).
if command -v ccache > /dev/null && [ -z "${EM_COMPILER_WRAPPER:-}" ]; then
  export EM_COMPILER_WRAPPER=ccache
fi

cxxflags=(-std=c++20 -O3 -DNDEBUG -Iinclude -isystem /usr/include/eigen3 -Wall -Wextra)
# Flags of the link; a change to them must relink.
ldflags=(
  -O3
  -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createMannequinKinematicsModule
  # web/worker only: Node loads the .wasm bytes itself (the wrapper passes
  # wasmBinary), because emscripten 3.1's Node path of an ES module uses
  # __dirname and fails under Node 20.
  -sENVIRONMENT=web,worker
  -sALLOW_MEMORY_GROWTH=1
  -sFILESYSTEM=0
  -sEXPORTED_FUNCTIONS=_malloc,_free
  -sEXPORTED_RUNTIME_METHODS=UTF8ToString,stringToUTF8,lengthBytesUTF8
)
headers=(include/mannequin/core/*.h include/mannequin/body/*.h include/mannequin/kinematics/*.h)
newest_header="$(ls -t "${headers[@]}" | head -n 1)"

objects=()
changed=0
for src in "${sources[@]}"; do
  obj="$out/obj/$(echo "$src" | tr '/' '_').o"
  objects+=("$obj")
  if [ ! -f "$obj" ] || [ "$src" -nt "$obj" ] || [ "$newest_header" -nt "$obj" ] ||
     [ "$script" -nt "$obj" ]; then
    echo "build-wasm: em++ $src"
    em++ "${cxxflags[@]}" -c "$src" -o "$obj"
    changed=1
  fi
done

if [ "$changed" = 1 ] || [ ! -f "$module" ] || [ ! -f "${module%.mjs}.wasm" ] ||
   [ "$script" -nt "$module" ]; then
  echo "build-wasm: linking $module"
  em++ "${objects[@]}" "${ldflags[@]}" -o "$module"
fi

for f in "${copied[@]}"; do
  if ! cmp -s "$f" "$out/$(basename "$f")"; then
    cp "$f" "$out/$(basename "$f")"
  fi
done
