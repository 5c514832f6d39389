#!/usr/bin/env bash
# patchwork serve's figures (docs/performance.md): 64 concurrent connections against the real
# server process.
#   1. warm: tiles baked into a cache first, with their content rows (bake --content); then
#      served from the cache file with the memory cache off (an SQLite read of the GLB per
#      request), and from memory. Clients: wrk (Debian's; epoll,
#      2 threads, 64 connections, 10 s, bench/serve_paths.lua), which leaves the server most of
#      the machine, and bench/serve_load (64 blocking client threads that also check every
#      status), which takes about two thirds of it on two cores;
#   2. uncached: every request a tile nobody has built (serve_load, each tile once), against
#      `bake` of as many tiles on the same number of threads;
#   3. held connections: a normal client while 10,000 slow and idle ones are open
#      (bench/serve_connections.py).
# Usage: bench/serve_bench.sh [BUILD_DIR] [THREADS]   (default build, 2)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
threads=${2:-2}
patchwork="$build/patchwork"
load="$build/bench/serve_load"
tmp=$(mktemp -d)
pid=""
cleanup() { [ -n "$pid" ] && kill "$pid" 2>/dev/null; wait 2>/dev/null; rm -rf "$tmp"; }
trap cleanup EXIT

# Level-0 tile paths of a region under root level 9 (implicit depth 9, x = X + 256, y = 255 - Z),
# under the content id the running server's tileset.json names.
paths() {  # X0 X1 Z0 Z1 FILE
  local tiles
  tiles=$(curl -s "http://127.0.0.1:$port/tileset.json" | python3 -c 'import json, sys; print(json.load(sys.stdin)["root"]["content"]["uri"].split("/{level}")[0])')
  : > "$5"
  for ((z = $3; z <= $4; z++)); do for ((x = $1; x <= $2; x++)); do
    echo "/$tiles/9/$((x + 256))/$((255 - z)).glb" >> "$5"
  done; done
}

start() {  # serve options...
  "$patchwork" serve --port 0 --threads "$threads" "$@" > "$tmp/serve.log" 2>&1 &
  pid=$!
  for _ in $(seq 100); do grep -q '^listening on' "$tmp/serve.log" 2>/dev/null && break; sleep 0.1; done
  port=$(head -1 "$tmp/serve.log" | sed -E 's|.*:([0-9]+)/$|\1|')
}
stop() { kill -TERM "$pid"; wait "$pid" || true; pid=""; tail -1 "$tmp/serve.log"; }

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $threads generation threads"

# 1. Warm: a cache baked with its content rows (the GLB as served, and gzipped).
bake_out=$("$patchwork" bake --region -16:15,-16:15 --cache "$tmp/cache.sqlite" --threads "$threads" --quiet --content)
echo "bake --content (1024 tiles into the cache): $bake_out"
wrk_run() {
  PATHS="$tmp/warm.txt" wrk -t2 -c64 -d10s --latency -s bench/serve_paths.lua "http://127.0.0.1:$port/" |
    grep -E 'Requests/sec|^ +(50|99)%|requests in|Socket errors|Non-2xx'
}
start --cache "$tmp/cache.sqlite" --memory-mb 0
paths -16 15 -16 15 "$tmp/warm.txt"   # 1024 tiles
echo "warm, from the cache file (memory cache off), wrk, 64 connections:"
wrk_run
echo "warm, from the cache file (memory cache off), serve_load, 64 clients x 1024 tiles:"
"$load" --port "$port" --clients 64 --paths "$tmp/warm.txt" --rounds 1
stop
start --cache "$tmp/cache.sqlite"
"$load" --port "$port" --clients 64 --paths "$tmp/warm.txt" --split > /dev/null   # fill the memory cache
echo "warm, from memory, wrk, 64 connections:"
wrk_run
echo "warm, from memory, serve_load, 64 clients x 1024 tiles:"
"$load" --port "$port" --clients 64 --paths "$tmp/warm.txt" --rounds 1
stop

# 2. Uncached: another 1024 tiles, each asked for once, against bake of the same tiles, twice
#    each and alternated (bake itself varies between runs). The server as it runs by default,
#    keeping what it built in memory, and with the memory cache off: on this VM the first touch
#    of each fresh page the cache fills costs 4-9 us.
for round in 1 2; do
  for memory in 256 0; do
    # Every client is 127.0.0.1: the per-client cap must allow all 64 clients' builds.
    start --queue 256 --builds-per-client 1024 --memory-mb "$memory"
    paths -48 -17 -16 15 "$tmp/cold.txt"
    echo "uncached, memory cache ${memory} MiB, 64 clients, 1024 distinct tiles (each built on request):"
    "$load" --port "$port" --clients 64 --paths "$tmp/cold.txt" --split
    stop
  done
  echo "bake of the same 1024 tiles on $threads threads:"
  rm -f "$tmp/cold.sqlite"
  "$patchwork" bake --region -48:-17,-16:15 --cache "$tmp/cold.sqlite" --threads "$threads" --quiet
done

# 3. Held connections: 5000 half-open and 5000 idle keep-alive ones, and a normal client's
#    requests from memory with and without them.
echo "held connections (bench/serve_connections.py):"
python3 bench/serve_connections.py --build "$build"
