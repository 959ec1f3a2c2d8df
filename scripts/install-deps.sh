#!/usr/bin/env bash
# Installs the Debian packages (and, where a front end exists, the npm
# packages) the project needs. Idempotent: installs only what is missing.
# Usage: install-deps.sh [--fuzz]   (--fuzz: also clang and libFuzzer, for make fuzz)
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  # Caches compiled objects (CMakeLists.txt): rebuilds of unchanged sources
  # skip the compiler.
  ccache
  libeigen3-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcairo2-dev
  # JPEG photos for the tracer (decoding; the EXIF orientation tag).
  libjpeg62-turbo-dev libexif-dev
  libtorch-dev
  # libtorch's matrix products go through the libblas.so.3 alternative,
  # which is otherwise the unoptimised reference BLAS; OpenBLAS (the OpenMP
  # build, sharing libtorch's libgomp threads) makes training 1.6x faster.
  libopenblas0-openmp
  libcpp-httplib-dev
  libsqlite3-dev
  emscripten
  nodejs
  chromium
  wrk
)
if [ "${1:-}" = "--fuzz" ]; then
  packages+=(clang libclang-rt-dev)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed"; then
    missing+=("$p")
  fi
done

# Debian's nodejs comes without npm; Node.js builds that bundle npm provide it.
if ! command -v npm > /dev/null; then
  missing+=(npm)
fi

if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Node packages for the external checks (gltf-validator, three's BVHLoader).
if [ -f tools/node/package.json ]; then
  if [ ! -d tools/node/node_modules ] || [ tools/node/package-lock.json -nt tools/node/node_modules ]; then
    echo "install-deps: npm ci in tools/node"
    (cd tools/node && npm ci --no-audit --no-fund --loglevel=error)
  fi
fi

# The web front end's packages (three, Vite, TypeScript, playwright-core;
# playwright-core drives Debian's chromium and never downloads a browser).
if [ -f web/package.json ]; then
  if [ ! -d web/node_modules ] || [ web/package-lock.json -nt web/node_modules ]; then
    echo "install-deps: npm ci in web"
    (cd web && npm ci --no-audit --no-fund --loglevel=error)
    touch web/node_modules
  fi
fi
