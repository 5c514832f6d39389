#!/usr/bin/env bash
# Installs what is missing (scripts/setup.sh), then configures and builds Patchwork in build/
# (Release, Ninja, ccache when present). Extra arguments go to the CMake configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j2
