#!/usr/bin/env bash
# Starts `patchwork serve` on a free port and runs the three HTTP checks against it:
# check_tileset.mjs (the tileset's rules), check_http.mjs (abuse and caching) and
# load_check.mjs (64 clients at once); then stops the server with SIGTERM and asserts that it
# exits with status 0 within 10 s.
#
#   tests/tiles3d/run_serve_checks.sh PATCHWORK_BINARY [world options...]
#
# The server gets a short generation queue (PATCHWORK_SERVE_QUEUE, default 8) so that 64
# clients overflow it and load_check sees the 503 + Retry-After path, not only 200s.
# Extra check_tileset.mjs arguments: CHECK_TILESET_ARGS. Exit 77 (skip) without node or the
# validator install (npm ci --prefix tests/gltf); 1 when any step fails; 2 on a usage error.
set -u

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ $# -lt 1 ]; then echo "usage: $0 PATCHWORK_BINARY [world options...]" >&2; exit 2; fi
bin="$1"; shift
command -v node >/dev/null 2>&1 || { echo "skip: node not found"; exit 77; }
[ -d "$here/../gltf/node_modules/gltf-validator" ] || { echo "skip: $here/../gltf/node_modules missing (npm ci --prefix tests/gltf)"; exit 77; }
[ -x "$bin" ] || { echo "error: $bin is not an executable" >&2; exit 2; }

work="$(mktemp -d)"
server_pid=""
cleanup() {
  # Only the server this script started, by its pid; SIGKILL because a clean stop was
  # already asked for (or the script failed before asking).
  if [ -n "$server_pid" ] && kill -0 "$server_pid" 2>/dev/null; then kill -KILL "$server_pid" 2>/dev/null; fi
  rm -rf "$work"
}
trap cleanup EXIT

failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
show_server_log() { echo "--- server stderr (last 20 lines)"; tail -n 20 "$work/stderr"; echo "---"; }

queue="${PATCHWORK_SERVE_QUEUE:-8}"
echo "+ $bin serve --port 0 --threads 2 --queue $queue $*"
"$bin" serve --port 0 --threads 2 --queue "$queue" "$@" >"$work/stdout" 2>"$work/stderr" &
server_pid=$!

# The first stdout line, within 30 s (layout: exactly "listening on http://ADDR:PORT/").
line=""
for _ in $(seq 300); do
  if [ "$(wc -l <"$work/stdout")" -ge 1 ]; then line="$(head -n 1 "$work/stdout")"; break; fi
  if ! kill -0 "$server_pid" 2>/dev/null; then break; fi
  sleep 0.1
done
if [ -z "$line" ]; then
  kill -0 "$server_pid" 2>/dev/null && fail "no stdout line within 30 s" || fail "the server exited before printing its address"
  show_server_log
  exit 1
fi
if [[ ! "$line" =~ ^listening\ on\ (http://[^[:space:]]+:[0-9]+/)$ ]]; then
  fail "first stdout line is not 'listening on http://ADDR:PORT/': '$line'"
  show_server_log
  exit 1
fi
url="${BASH_REMATCH[1]}"
echo "server pid $server_pid at $url"

run_step() {
  echo "+ $*"
  "$@"
  local rc=$?
  [ $rc -eq 0 ] || fail "$(basename "$2") exited with $rc"
}
# Strict: tree canopies that lean over a tile's border are inside the tile's TILE_BOUNDING_BOX
# (tile metadata in every subtree), so no --instance-tolerance-m.
# shellcheck disable=SC2086  # CHECK_TILESET_ARGS is a word list on purpose
run_step node "$here/check_tileset.mjs" "$url" ${CHECK_TILESET_ARGS:-}
run_step node "$here/check_http.mjs" "$url"
run_step node "$here/load_check.mjs" "$url" --clients 64

# layout: SIGINT/SIGTERM stop it with exit status 0; builds in progress finish first, so
# allow 10 s.
if kill -0 "$server_pid" 2>/dev/null; then
  echo "+ kill -TERM $server_pid"
  kill -TERM "$server_pid"
  stopped=0
  for _ in $(seq 100); do
    if ! kill -0 "$server_pid" 2>/dev/null; then stopped=1; break; fi
    sleep 0.1
  done
  if [ $stopped -eq 1 ]; then
    wait "$server_pid"; status=$?
    server_pid=""
    [ $status -eq 0 ] && echo "server exited with status 0 after SIGTERM" || fail "server exited with status $status after SIGTERM (want 0)"
  else
    fail "server still running 10 s after SIGTERM"
  fi
else
  wait "$server_pid"; status=$?
  server_pid=""
  fail "the server died during the checks (status $status)"
fi
tail -n 1 "$work/stdout"
if [ $failures -ne 0 ]; then show_server_log; echo "run_serve_checks: $failures failure(s)"; exit 1; fi
echo "run_serve_checks: all passed"
