#!/usr/bin/env bash
# docs/nginx-static.conf as it is, hosting a static export (--gzip) on loopback: every file
# with its media type, tileset.json and the subtrees from their .gz siblings, tiles gzipped on
# the fly and plain otherwise, CORS everywhere, tiles and subtrees immutable and the entry
# points revalidated, the manifests not served. curl fetches; each body is compared with the
# file. Stops everything it started.
# usage: nginx_static.sh PATCHWORK
set -euo pipefail
patchwork=$1
here=$(cd "$(dirname "$0")" && pwd)
for tool in nginx curl python3 gzip; do
  command -v "$tool" >/dev/null || { echo "nginx_static: $tool is missing (scripts/setup.sh installs it)"; exit 1; }
done
tmp=$(mktemp -d)
static_nginx_pid=""
cleanup() { [ -n "$static_nginx_pid" ] && kill "$static_nginx_pid" 2>/dev/null; wait 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT
fail() { echo "nginx_static: FAIL: $*"; exit 1; }
# shellcheck source=tests/tiles3d/static_nginx.sh
source "$here/static_nginx.sh"

site=$tmp/site
"$patchwork" export --format 3dtiles --region -4:3,-4:3 --levels 0:2 --root-level 6 --gzip --quiet --out "$site" | tail -1
chmod -R a+rX "$tmp"
start_static_nginx "$site" "$tmp/nginx" || fail "nginx did not start"

# fetch PATH OUT [curl options]: the status; headers in OUT.h.
fetch() { local path=$1 out=$2; shift 2; curl -s --max-time 30 -D "$out.h" -o "$out" -w '%{http_code}' "$@" "$static_url$path"; }
header() { grep -i "^$1:" "$2.h" | head -1 | cut -d: -f2- | tr -d '\r' | sed 's/^ *//'; }
expect_header() {  # NAME OUT WANT
  local got
  got=$(header "$1" "$2")
  [ "$got" = "$3" ] || fail "$4: $1 is '$got', not '$3'"
}
checks=0
# check PATH TYPE CACHE: plain and gzipped, each body the file's bytes.
check() {
  local path=$1 type=$2 cache=$3 file=$site$1 status
  status=$(fetch "$path" "$tmp/plain")
  [ "$status" = 200 ] || fail "$path: status $status"
  expect_header Content-Type "$tmp/plain" "$type" "$path"
  expect_header Cache-Control "$tmp/plain" "$cache" "$path"
  expect_header Access-Control-Allow-Origin "$tmp/plain" "*" "$path"
  [ -z "$(header Content-Encoding "$tmp/plain")" ] || fail "$path: gzipped for a client that did not ask"
  cmp -s "$tmp/plain" "$file" || fail "$path: the body is not the file"
  status=$(fetch "$path" "$tmp/gz" -H 'Accept-Encoding: gzip')
  [ "$status" = 200 ] || fail "$path (gzip): status $status"
  expect_header Content-Encoding "$tmp/gz" gzip "$path"
  expect_header Vary "$tmp/gz" Accept-Encoding "$path"
  gzip -dc "$tmp/gz" | cmp -s - "$file" || fail "$path: the gzipped body is not the file"
  checks=$((checks + 1))
}
immutable="public, max-age=31536000, immutable"
check /tileset.json "application/json; charset=utf-8" no-cache
# From the .gz sibling, not compressed again: the same bytes as the file beside it.
fetch /tileset.json "$tmp/gz" -H 'Accept-Encoding: gzip' >/dev/null
cmp -s "$tmp/gz" "$site/tileset.json.gz" || fail "tileset.json: not served from tileset.json.gz (gzip_static)"
subtree=$(cd "$site" && find subtrees -name '*.subtree' | sort | head -1)
check "/$subtree" application/octet-stream "$immutable"
fetch "/$subtree" "$tmp/gz" -H 'Accept-Encoding: gzip' >/dev/null
cmp -s "$tmp/gz" "$site/$subtree.gz" || fail "$subtree: not served from its .gz sibling"
for tile in $(cd "$site" && find tiles -name '*.glb' | sort | sed -n '1p;$p'); do
  check "/$tile" model/gltf-binary "$immutable"
done
check /index.html "text/html; charset=utf-8" no-cache
check /viewer.js "text/javascript; charset=utf-8" no-cache
for path in /manifests/export.json /manifests/shard-0-of-1.txt /no-such-file; do
  status=$(fetch "$path" "$tmp/x")
  [ "$status" = 404 ] || fail "$path: status $status, not 404"
done
echo "nginx_static: passed ($checks files with their types, caching, CORS and gzip; the manifests not served)"
