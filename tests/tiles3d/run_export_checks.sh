#!/usr/bin/env bash
# Exports a small 3D Tiles tileset (at root levels 9 and 5), serves each directory with
# Python's static file server and runs check_tileset.mjs against it, with the export's own arguments as the expected
# availability (so it also asserts that exactly the requested tiles, and their ancestors, are
# available).
#
#   tests/tiles3d/run_export_checks.sh PATCHWORK_BINARY
#
# Exit 77 (skip) without node, python3 or the validator install (npm ci --prefix tests/gltf);
# 1 when a step fails; 2 on a usage error.
set -u

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ $# -ne 1 ]; then echo "usage: $0 PATCHWORK_BINARY" >&2; exit 2; fi
bin="$1"
command -v node >/dev/null 2>&1 || { echo "skip: node not found"; exit 77; }
command -v python3 >/dev/null 2>&1 || { echo "skip: python3 not found"; exit 77; }
[ -d "$here/../gltf/node_modules/gltf-validator" ] || { echo "skip: $here/../gltf/node_modules missing (npm ci --prefix tests/gltf)"; exit 77; }
[ -x "$bin" ] || { echo "error: $bin is not an executable" >&2; exit 2; }

region="-2:1,-2:1"
levels="0:2"
work="$(mktemp -d)"
http_pid=""
cleanup() {
  if [ -n "$http_pid" ] && kill -0 "$http_pid" 2>/dev/null; then kill "$http_pid" 2>/dev/null; wait "$http_pid" 2>/dev/null; fi
  rm -rf "$work"
}
trap cleanup EXIT

failures=0
# Root level 9 (the default) has availableLevels 10 = two whole subtree layers of 5 levels;
# root level 5 (6 levels) ends in a partial layer, whose subtrees must mark the levels past
# availableLevels unavailable. The first is the default delivery (meshopt, in the tileset's own
# frame); the second uncompressed, on the globe and with .gz siblings. EXPORT_ROOT_LEVELS
# overrides the list of root levels.
declare -A delivery=([9]="" [5]="--compression none --georeference 46.5,7.9,500 --gzip")
for K in ${EXPORT_ROOT_LEVELS:-9 5}; do
  dir="$work/tileset-K$K"
  extra="${delivery[$K]:-}"
  echo "+ $bin export --format 3dtiles --region $region --levels $levels --root-level $K $extra --out $dir"
  # shellcheck disable=SC2086 # $extra is a list of options
  if ! "$bin" export --format 3dtiles --region "$region" --levels "$levels" --root-level "$K" $extra --out "$dir"; then
    echo "FAIL: export (root level $K) exited with an error"; failures=$((failures + 1)); continue
  fi
  if [[ "$extra" == *--gzip* ]]; then
    # Every tileset.json and subtree has a .gz sibling with the same bytes inside; tiles have none.
    for f in "$dir/tileset.json" $(find "$dir/subtrees" -name '*.subtree'); do
      if [ ! -f "$f.gz" ] || ! cmp -s <(gzip -dc "$f.gz") "$f"; then echo "FAIL: $f.gz is missing or not $f gzipped"; failures=$((failures + 1)); break; fi
    done
    [ -z "$(find "$dir/tiles" -name '*.gz')" ] || { echo "FAIL: tiles got .gz siblings"; failures=$((failures + 1)); }
  fi

  # Port 0: the kernel picks a free port and http.server prints it, so there is no window in
  # which another process could take a port chosen beforehand. -u: print it unbuffered.
  # A log of its own per server: the background shell truncates a shared one only when it gets
  # to run, so the loop below could read the previous server's port (it did, once, in CI).
  log="$work/http-K$K.log"
  echo "+ python3 -m http.server --bind 127.0.0.1 0 -d $dir"
  python3 -u -m http.server --bind 127.0.0.1 0 -d "$dir" >"$log" 2>&1 &
  http_pid=$!
  port=""
  for _ in $(seq 100); do
    port="$(sed -n 's/^Serving HTTP on .* port \([0-9]*\) .*/\1/p' "$log" 2>/dev/null)"
    [ -n "$port" ] && break
    kill -0 "$http_pid" 2>/dev/null || break
    sleep 0.1
  done
  if [ -z "$port" ]; then echo "FAIL: python3 http.server did not start"; cat "$log"; exit 1; fi
  url="http://127.0.0.1:$port/"

  # --max-tiles 48: every content tile of this small export gets the full check (24 tiles).
  # Strict (no --instance-tolerance-m): the subtrees' TILE_BOUNDING_BOX tile metadata holds
  # the tree canopies that lean over a tile's border.
  echo "+ node check_tileset.mjs $url --expect-region $region --expect-levels $levels --max-tiles 48"
  if ! node "$here/check_tileset.mjs" "$url" --expect-region "$region" --expect-levels "$levels" --max-tiles 48; then
    echo "FAIL: check_tileset.mjs on the root level $K export"; failures=$((failures + 1))
  fi
  kill "$http_pid" 2>/dev/null; wait "$http_pid" 2>/dev/null; http_pid=""
done
if [ $failures -ne 0 ]; then echo "run_export_checks: $failures failure(s)"; exit 1; fi
echo "run_export_checks: all passed"
