#!/usr/bin/env bash
# The web viewer in a real browser (browser_check.mjs: headless Debian chromium through
# playwright-core), twice, and CesiumJS once (cesium_check.mjs):
#   1. served live by `patchwork serve --port 0`: tiles of at least 3 levels, no console error,
#      sky above land, and the ground, walking, view links, level colours and touch (measured
#      against the server's /height);
#   2. a static, georeferenced `export --format 3dtiles` hosted by nginx with
#      docs/nginx-static.conf: the same checks, the ground measured against the live server of
#      the same world; then SIGTERM must stop that server with exit status 0;
#   3. CesiumJS (npm cesium) on a georeferenced live server, with no placement code: tiles of at
#      least 3 levels, no failed tile, no console error, sky above land on the globe.
# Usage: run_browser_checks.sh PATCHWORK_BINARY OUT_DIR. Exits 77 (skipped) when chromium,
# node or the npm packages are missing.
set -euo pipefail
patchwork=$1
out=$2
here=$(cd "$(dirname "$0")" && pwd)
for need in node chromium python3; do
  command -v "$need" >/dev/null || { echo "skipped: $need is not installed (scripts/setup.sh)"; exit 77; }
done
[ -d "$here/node_modules/playwright-core" ] || { echo "skipped: tests/browser/node_modules is missing (scripts/setup.sh)"; exit 77; }
mkdir -p "$out"
tmp=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$tmp"; }
trap cleanup EXIT

# Waits for a line matching $2 in file $1 (30 s).
wait_for() { for _ in $(seq 300); do grep -q "$2" "$1" 2>/dev/null && return 0; sleep 0.1; done; echo "timed out waiting for '$2' in $1"; cat "$1"; return 1; }

echo "== 1. patchwork serve"
"$patchwork" serve --port 0 --threads 2 > "$tmp/serve.log" 2>&1 &
serve_pid=$!
pids+=("$serve_pid")
wait_for "$tmp/serve.log" '^listening on http://'
url=$(head -1 "$tmp/serve.log" | sed 's/^listening on //')
node "$here/browser_check.mjs" "$url" "$out/browser-serve.png" --min-levels 3 --ground-url "$url"

echo "== 2. a static export under nginx (docs/nginx-static.conf)"
command -v nginx >/dev/null || { echo "FAIL: nginx is missing (scripts/setup.sh)"; exit 1; }
"$patchwork" export --format 3dtiles --region -8:7,-8:7 --levels 0:3 --threads 2 --georeference 46.5,7.9,500 --gzip --quiet --out "$tmp/site" | tail -1
chmod -R a+rX "$tmp"
# shellcheck source=tests/tiles3d/static_nginx.sh
source "$here/../tiles3d/static_nginx.sh"
start_static_nginx "$tmp/site" "$tmp/nginx"
pids+=("$static_nginx_pid")
# A coarser pixel error than the viewer's default, so the 4 km region shows three levels from
# the start camera (at 2 px levels 0 and 1 cover all of it).
node "$here/browser_check.mjs" "$static_url/?pixel-error=8" "$out/browser-export.png" --min-levels 3 --ground-url "$url"
kill -TERM "$serve_pid"
status=0
wait "$serve_pid" || status=$?
tail -1 "$tmp/serve.log"
[ "$status" -eq 0 ] || { echo "FAIL: serve exited with status $status after SIGTERM"; exit 1; }

echo "== 3. CesiumJS on a georeferenced live server"
[ -f "$here/node_modules/cesium/Build/Cesium/Cesium.js" ] || { echo "FAIL: tests/browser/node_modules/cesium is missing (scripts/setup.sh)"; exit 1; }
"$patchwork" serve --port 0 --threads 2 --georeference 46.5,7.9,500 > "$tmp/serve-globe.log" 2>&1 &
globe_pid=$!
pids+=("$globe_pid")
wait_for "$tmp/serve-globe.log" '^listening on http://'
globe=$(head -1 "$tmp/serve-globe.log" | sed 's/^listening on //')
mkdir -p "$tmp/cesium-page"
cp "$here/cesium.html" "$tmp/cesium-page/index.html"
ln -s "$here/node_modules/cesium/Build/Cesium" "$tmp/cesium-page/cesium"
page_port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
python3 -m http.server --bind 127.0.0.1 --directory "$tmp/cesium-page" "$page_port" > "$tmp/http-cesium.log" 2>&1 &
pids+=("$!")
for _ in $(seq 100); do python3 -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$page_port/')" 2>/dev/null && break; sleep 0.1; done
node "$here/cesium_check.mjs" "http://127.0.0.1:$page_port/?tileset=${globe}tileset.json" "$out/browser-cesium.png" --min-levels 3
echo "PASS"
