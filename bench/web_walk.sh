#!/usr/bin/env bash
# The browser viewer's far view and its frame time walking against moving the same way with the
# ground off (bench/web_walk.mjs), on a warm `patchwork serve` of the default world, in headless
# chromium (SwiftShader). Not in CI.
#   bench/web_walk.sh [BUILD_DIR]     (default build; needs scripts/setup.sh's npm packages)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
log=$(mktemp)
"$build/patchwork" serve --port 0 --threads 2 > "$log" 2>&1 &
pid=$!
trap 'kill "$pid" 2>/dev/null || true; wait 2>/dev/null || true; rm -f "$log"' EXIT
for _ in $(seq 100); do grep -q '^listening on' "$log" 2>/dev/null && break; sleep 0.1; done
url=$(head -1 "$log" | sed 's/^listening on //')
node bench/web_walk.mjs "$url"
