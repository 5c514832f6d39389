#!/usr/bin/env bash
# docs/nginx-serve.conf as it is, in front of `patchwork serve`, on loopback: a self-signed
# certificate, nginx on two free ports, and curl fetching the tileset and tiles over https with
# HTTP/2; the proxy's cache, gzip, the client's address in the server's log, the https redirect
# and /metrics kept from the internet. Stops everything it started, within two minutes.
# usage: nginx_front.sh PATCHWORK
set -euo pipefail
patchwork=$1
root=$(cd "$(dirname "$0")/../.." && pwd)
for tool in nginx openssl curl python3; do
  command -v "$tool" >/dev/null || { echo "nginx_front: $tool is missing (scripts/setup.sh installs it)"; exit 1; }
done
tmp=$(mktemp -d)
serve_pid="" nginx_pid=""
cleanup() {
  [ -n "$nginx_pid" ] && kill "$nginx_pid" 2>/dev/null
  [ -n "$serve_pid" ] && kill "$serve_pid" 2>/dev/null
  wait 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "nginx_front: $*"; [ -f "$tmp/error.log" ] && tail -5 "$tmp/error.log"; exit 1; }
free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

openssl req -x509 -newkey rsa:2048 -nodes -days 2 -subj "/CN=localhost" -addext "subjectAltName=IP:127.0.0.1" \
  -keyout "$tmp/key.pem" -out "$tmp/cert.pem" 2>/dev/null

"$patchwork" serve --port 0 --root-level 6 --trusted-proxy 127.0.0.1 --access-log "$tmp/serve.log" > "$tmp/serve.out" 2>&1 &
serve_pid=$!
for _ in $(seq 100); do grep -q '^listening on' "$tmp/serve.out" 2>/dev/null && break; sleep 0.1; done
port=$(head -1 "$tmp/serve.out" | sed -nE 's|^listening on http://127.0.0.1:([0-9]+)/$|\1|p')
[ -n "$port" ] || fail "serve did not start: $(cat "$tmp/serve.out")"

# The documented file with this run's names, ports and paths; each replacement must happen, so
# a change to the file that this test no longer covers fails here.
https=$(free_port) http=$(free_port)
mkdir -p "$tmp/cache"
cp "$root/docs/nginx-serve.conf" "$tmp/patchwork.conf"
replace() {
  grep -qF "$1" "$tmp/patchwork.conf" || fail "docs/nginx-serve.conf no longer holds '$1'"
  python3 - "$tmp/patchwork.conf" "$1" "$2" <<'EOF'
import sys
path, old, new = sys.argv[1:]
with open(path) as f: text = f.read()
with open(path, 'w') as f: f.write(text.replace(old, new))
EOF
}
replace "/var/cache/nginx/patchwork" "$tmp/cache"
replace "server 127.0.0.1:8080;" "server 127.0.0.1:$port;"
replace "listen 443 ssl http2;" "listen 127.0.0.1:$https ssl http2;"
replace "listen 80;" "listen 127.0.0.1:$http;"
replace "/etc/ssl/certs/tiles.example.org.pem" "$tmp/cert.pem"
replace "/etc/ssl/private/tiles.example.org.key" "$tmp/key.pem"
# shellcheck source=tests/support/nginx.sh
source "$root/tests/support/nginx.sh"
nginx_config "$tmp" "$tmp/patchwork.conf"
nginx_start "$tmp" || fail "nginx did not start"
base="https://127.0.0.1:$https"
for _ in $(seq 100); do curl -ks -o /dev/null "$base/healthz" && break; sleep 0.1; done

fetch() {  # URL OUT [curl options]: prints "HTTP-VERSION STATUS", headers in OUT.h
  local url=$1 out=$2; shift 2
  curl -ks --http2 --max-time 30 -D "$out.h" -o "$out" -w '%{http_version} %{http_code}' "$@" "$url"
}
header() { grep -i "^$1:" "$2.h" | head -1 | cut -d: -f2- | tr -d '\r' | sed 's/^ *//'; }

# The tileset over TLS and HTTP/2, and gzip for a client that asks.
[ "$(fetch "$base/tileset.json" "$tmp/ts")" = "2 200" ] || fail "tileset.json is not 200 over HTTP/2"
python3 -c 'import json, sys; assert json.load(open(sys.argv[1]))["asset"]["version"] == "1.1"' "$tmp/ts" || fail "tileset.json is not a 3D Tiles 1.1 tileset"
[ "$(fetch "$base/tileset.json" "$tmp/tsz" -H 'Accept-Encoding: gzip')" = "2 200" ] || fail "gzip request failed"
[ "$(header content-encoding "$tmp/tsz")" = "gzip" ] || fail "tileset.json is not gzipped for a client that asks"
cmp -s <(gzip -dc "$tmp/tsz") "$tmp/ts" || fail "the gzipped tileset.json is not the tileset"
# Tile URLs name the world and the encoding: the content template's first segments.
tiles=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["root"]["content"]["uri"].split("/{level}")[0])' "$tmp/ts")

# A tile: a miss, then the proxy's copy, the same bytes; gzipped on request.
[ "$(fetch "$base/$tiles/6/33/31.glb" "$tmp/t1")" = "2 200" ] || fail "a tile is not 200 over HTTP/2"
[ "$(head -c 4 "$tmp/t1")" = "glTF" ] || fail "the tile is not binary glTF"
[ "$(header x-cache-status "$tmp/t1")" = "MISS" ] || fail "the first request for a tile is not a cache miss"
[ "$(fetch "$base/$tiles/6/33/31.glb" "$tmp/t2")" = "2 200" ] || fail "the tile again"
[ "$(header x-cache-status "$tmp/t2")" = "HIT" ] || fail "the second request for a tile does not come from the proxy's cache"
cmp -s "$tmp/t1" "$tmp/t2" || fail "the cached tile differs from the first"
[ "$(header cache-control "$tmp/t2")" = "public, max-age=31536000, immutable" ] || fail "the tile lost its Cache-Control"
[ "$(fetch "$base/$tiles/6/34/31.glb" "$tmp/t3" -H 'Accept-Encoding: gzip')" = "2 200" ] || fail "a gzipped tile"
[ "$(header content-encoding "$tmp/t3")" = "gzip" ] || fail "a tile is not gzipped for a client that asks"
gzip -dc "$tmp/t3" | head -c 4 | grep -q glTF || fail "the gzipped tile is not binary glTF"

# The client as the server sees it: the address nginx saw, not nginx's own.
[ "$(fetch "$base/$tiles/6/35/31.glb" "$tmp/t4" --interface 127.0.0.5)" = "2 200" ] || fail "a tile from 127.0.0.5"
# Metrics are for the operator only: refused to a client that is not on the proxy's machine.
[ "$(fetch "$base/metrics" "$tmp/m" --interface 127.0.0.5)" = "2 403" ] || fail "/metrics is open to other addresses"
[ "$(fetch "$base/metrics" "$tmp/m")" = "2 200" ] || fail "/metrics is closed to 127.0.0.1"
# http:// sends the client to https://.
[ "$(curl -s -o /dev/null -w '%{http_code} %{redirect_url}' "http://127.0.0.1:$http/tileset.json")" = "301 https://127.0.0.1/tileset.json" ] ||
  fail "http:// does not redirect to https://"

kill -TERM "$serve_pid"
wait "$serve_pid" || fail "serve did not exit 0 on SIGTERM"
serve_pid=""
grep -q " 127\.0\.0\.5 GET /$tiles/6/35/31\.glb 200 " "$tmp/serve.log" || fail "the server's log does not name the client nginx saw: $(cat "$tmp/serve.log")"
if [ "$(grep -c " GET /$tiles/6/33/31\.glb " "$tmp/serve.log")" -ne 1 ]; then
  fail "a cached tile was asked of the server again"
fi
echo "nginx_front: TLS, HTTP/2, the proxy cache, gzip, the client address, the redirect and /metrics behave as docs/nginx-serve.conf says"
echo "  tileset.json $(stat -c %s "$tmp/ts") bytes, gzipped $(stat -c %s "$tmp/tsz"); tile $(gzip -dc "$tmp/t3" | wc -c) bytes, gzipped $(stat -c %s "$tmp/t3")"
