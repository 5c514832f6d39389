#!/usr/bin/env bash
# The main job: set up, build, and walk the default world in the viewer. Without a display
# (no $DISPLAY), it flies the autopilot under Xvfb instead and writes out/viewer.png and
# out/viewer-stats.json. Extra arguments go to patchwork-viewer (e.g. --seed 7).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh
mkdir -p out
if [ -n "${DISPLAY:-}" ]; then
  exec ./build/patchwork-viewer "$@"
fi
echo "run.sh: no display; flying the autopilot headlessly under Xvfb"
xvfb-run -a -s "-screen 0 1280x720x24" ./build/patchwork-viewer --frames 300 --autopilot \
  --screenshot out/viewer.png --stats-json out/viewer-stats.json "$@"
echo "run.sh: wrote $(pwd)/out/viewer.png and $(pwd)/out/viewer-stats.json"
