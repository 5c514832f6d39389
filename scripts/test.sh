#!/usr/bin/env bash
# Set up, build, and run the whole test suite with CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
# The Khronos glTF validator (npm), pinned by tests/gltf/package-lock.json.
[ -d tests/gltf/node_modules/gltf-validator ] || npm ci --prefix tests/gltf --no-audit --no-fund --silent
ctest --test-dir build --output-on-failure -j2
