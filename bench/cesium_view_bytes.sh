#!/usr/bin/env bash
# The bytes CesiumJS loads for its far view of a georeferenced `patchwork serve` from the
# world's start camera (docs/performance.md), for each compression: the first view (tiles not
# yet gzipped by the server) and the same view again in a fresh browser after five idle seconds.
# The uncompressed form is the tiles as the server sent them before they were compressed.
# Usage: bench/cesium_view_bytes.sh [BUILD_DIR]   (default build; needs scripts/setup.sh's npm packages)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
here=tests/browser
tmp=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$tmp"; }
trap cleanup EXIT
mkdir -p "$tmp/page"
cp "$here/cesium.html" "$tmp/page/index.html"
ln -s "$PWD/$here/node_modules/cesium/Build/Cesium" "$tmp/page/cesium"
page_port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
python3 -m http.server --bind 127.0.0.1 --directory "$tmp/page" "$page_port" > /dev/null 2>&1 &
pids+=("$!")
for compression in none meshopt; do
  "$build/patchwork" serve --port 0 --threads 2 --georeference 46.5,7.9,500 --compression "$compression" > "$tmp/serve.log" 2>&1 &
  pid=$!
  for _ in $(seq 100); do grep -q '^listening on' "$tmp/serve.log" 2>/dev/null && break; sleep 0.1; done
  url=$(head -1 "$tmp/serve.log" | sed 's/^listening on //')
  echo "$compression:"
  node "$here/cesium_check.mjs" "http://127.0.0.1:$page_port/?tileset=${url}tileset.json" "$tmp/$compression.png" --again |
    python3 -c 'import json, sys; d = json.load(sys.stdin); print(json.dumps({"ok": d["ok"], "first_view": d.get("bytes"), "again": d.get("bytesAgain")}))'
  kill -TERM "$pid"; wait "$pid" || true
done
