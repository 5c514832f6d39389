#!/usr/bin/env bash
# The main job: set up, build, and export a 3×3-tile region of the default world to OBJ.
# Extra arguments go to `patchwork export` (e.g. --seed 7, --set scale.y=2).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
./build/patchwork export --region -1:1,-1:1 --format obj --out out/default "$@"
