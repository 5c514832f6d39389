#!/usr/bin/env bash
# The golden content hashes. `scripts/golden.sh` checks this build against
# tests/golden/tile_hashes.txt (as CTest does); `scripts/golden.sh --update` adds the hashes of
# the current generator version, and refuses when that version already has different ones: a
# change of tile content must bump kGeneratorVersion (include/patchwork/world_params.hpp).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --build build -j2 --target patchwork-golden >/dev/null
if [ "${1:-}" = "--update" ]; then
  build/tests/golden/patchwork-golden --update tests/golden/tile_hashes.txt
else
  build/tests/golden/patchwork-golden --check tests/golden/tile_hashes.txt
fi
