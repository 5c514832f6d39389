#!/usr/bin/env bash
# Opens what `patchwork export --format gltf` writes in three.js (web/'s r187, GLTFLoader) in
# headless chromium and checks docs/export.md's advice about its sun: at three.js's
# defaults the 2,146 lx sun clips the terrain, with tone mapping and exposure 1/683 it neither
# clips nor darkens it (tests/browser/sun_check.mjs). Not part of CI (like check-blender.sh, a
# check of a client, not of our code); needs what scripts/setup.sh installs.
#
# usage: scripts/check-threejs.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
root=$(pwd)
work=$(mktemp -d)
server=""
trap '[ -n "$server" ] && kill "$server" 2>/dev/null; rm -rf "$work"' EXIT
"$build/patchwork" export --region 0:1,0:1 --format gltf --out "$work/export" >/dev/null
cp tests/browser/sun.html "$work/"
cp "$work/export/scene.glb" "$work/"
ln -s "$root/web/node_modules/three" "$work/three"
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
python3 -m http.server "$port" --bind 127.0.0.1 --directory "$work" >/dev/null 2>&1 &
server=$!
sleep 1
node tests/browser/sun_check.mjs "http://127.0.0.1:$port"
