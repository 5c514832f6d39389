#!/usr/bin/env bash
# Installs the Debian packages Patchwork needs to build and test. Idempotent: it asks apt-get
# only for what is missing, and says nothing when everything is already there.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev   # constrained Delaunay triangulation; serve's Asio and Beast
  libglm-dev                                          # vector math
  libtbb-dev                                          # threads
  libgtest-dev libgmock-dev libbenchmark-dev          # tests and benchmarks
  libtomlplusplus-dev                                 # world files
  libstb-dev                                          # PNG read/write
  libopenvdb-dev libboost-iostreams-dev               # clouds (OpenVDB's CMake module wants Boost.Iostreams)
  libtinygltf-dev nlohmann-json3-dev                  # glTF scenes, scene.json
  zlib1g-dev                                          # gzip of tileset.json and subtrees
  libcli11-dev                                        # the command line: options, their checks and --help
  libmeshoptimizer-dev                                # glTF meshes welded and ordered for the GPU's caches
  libsqlite3-dev libzstd-dev libxxhash-dev            # the tile cache
  libglfw3-dev libepoxy-dev libimgui-dev              # the viewer
  xvfb xauth libgl1-mesa-dri                          # headless viewer runs (tests): Xvfb and Mesa's llvmpipe
  gnuplot-nox                                         # patchwork bench --plot
  libembree-dev                                       # patchwork render (ray casting, path tracing)
  clang-14 libclang-rt-14-dev                         # the libFuzzer targets; the clang consumer of the installed package
  slurm-wlm munge sqlite3                             # the one-node Slurm test (tests/slurm)
  libcpp-httplib-dev                                  # the HTTP client of serve's tests and load generator
  nginx openssl curl                                  # the TLS and HTTP/2 front of docs/nginx-serve.conf (tests/serve)
  chromium python3                                    # the browser test of the web viewer; a static web server
  wrk                                                 # bench/serve_bench.sh (HTTP load)
  universal-ctags                                     # scripts/check-function-length.py (the tests)
  python3-jsonschema                                  # scene.json against docs/scene.schema.json (tests/scene)
)

# The web viewer (three.js, 3d-tiles-renderer) and the test tools (the Khronos glTF
# validator, playwright-core) are npm packages.
command -v npm >/dev/null 2>&1 || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# npm packages, each folder pinned by its package-lock.json; installed once (npm ci again
# after a lock changes).
cd "$(dirname "$0")/.."
for dir in web tests/gltf tests/browser; do
  lock="$dir/package-lock.json"
  stamp="$dir/node_modules/.package-lock.json"
  if [ -f "$lock" ] && { [ ! -f "$stamp" ] || [ "$lock" -nt "$stamp" ]; }; then
    echo "setup: npm ci --prefix $dir"
    npm ci --prefix "$dir" --no-audit --no-fund --silent
  fi
done
