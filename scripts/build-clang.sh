#!/usr/bin/env bash
# Builds the whole project with clang 14 (Debian's clang-14) in build-clang/ and runs the
# golden content hashes there: the same tiles as the g++ build, bit for bit. Not part of CI
# (a second full build doubles its time); the embed check in the test suite builds a clang
# consumer of the installed package on every run.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
CXX=clang++-14 cmake -S . -B build-clang -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DPATCHWORK_BUILD_TESTS=OFF -DPATCHWORK_BUILD_BENCH=OFF "$@" >/dev/null
cmake --build build-clang -j2
build-clang/tests/golden/patchwork-golden --check tests/golden/tile_hashes.txt
