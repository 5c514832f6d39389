#!/usr/bin/env bash
# Real faults, each on a file system made for it inside a private mount namespace (unshare -rm:
# root, or a user namespace where the kernel allows one), so nothing outside the test is
# mounted or touched:
#   * a read-only cache: serve serves what it holds without write-back and says so; bake,
#     cache merge and export refuse before any work, naming the file;
#   * a full disk (a small tmpfs, grown afterwards): bake, serve's write-back, export (obj,
#     gltf, 3dtiles) and cache merge stop or degrade naming the file and the cause, leave no
#     temporary and keep what was committed; a rerun with space gives an uninterrupted run's
#     result;
#   * kill -9 of serve in the middle of write-back: the cache verifies and every tile comes back
#     with the same bytes and ETag;
#   * SIGINT and SIGTERM during bake and export: exit 130 and 143, and a rerun completes to an
#     uninterrupted run's result.
# Prints "faults: N of N survived, 0 bytes lost" or fails naming the first fault not survived.
# usage: run_fault_checks.sh PATCHWORK
set -euo pipefail
patchwork=$(realpath "$1")
if [ "${PATCHWORK_FAULTS_NAMESPACE:-}" != 1 ]; then
  if ! unshare -rm true 2>/dev/null; then
    # CI runs as root, where this always works; elsewhere the kernel may forbid user namespaces.
    echo "faults: skipped: no private mount namespace here (unshare -rm: run as root, or allow user namespaces)"
    exit 77
  fi
  PATCHWORK_FAULTS_NAMESPACE=1 exec unshare -rm bash "$0" "$@"
fi
for tool in curl sqlite3 python3 sha256sum; do
  command -v "$tool" >/dev/null || { echo "faults: $tool is missing (scripts/setup.sh installs it)"; exit 1; }
done
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  for m in $(awk -v t="$tmp" '$2 ~ "^"t {print $2}' /proc/mounts | sort -r); do umount "$m" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
# A namespace that may not mount (a container without the capability) cannot make the faults.
mkdir -p "$tmp/probe"
if ! mount -t tmpfs -o size=64k tmpfs "$tmp/probe" 2>/dev/null; then
  echo "faults: skipped: this mount namespace cannot mount a tmpfs (a container without CAP_SYS_ADMIN?)"
  exit 77
fi
umount "$tmp/probe"
survived=0
fail() { echo "faults: FAIL: $*"; exit 1; }
ok() { survived=$((survived + 1)); echo "ok $survived: $*"; }
cd "$tmp"
world=(--set tile.size_m=64 --set tile.samples=65)  # small tiles: many of them fit a small disk
region=-4:3,-4:3

# A file system of SIZE at DIR (tmpfs), grown later with grow DIR SIZE.
small_disk() { mkdir -p "$1"; mount -t tmpfs -o "size=$2" tmpfs "$1"; }
grow() { mount -o "remount,size=$2" "$1"; }
read_only() { mount --bind "$1" "$1"; mount -o remount,bind,ro "$1"; }
rows() { sqlite3 "$1" 'SELECT lod, x, z, hex(data) FROM tiles ORDER BY lod, x, z' | sha256sum | cut -d' ' -f1; }
good_only() {
  local out
  out=$("$patchwork" cache verify "$1" 2>&1) || true
  grep -q ' tiles good, 0 bad' <<<"$out" || fail "$2 has bad tiles: $(tail -1 <<<"$out")"
}
no_temporaries() { [ -z "$(find "$1" -name '*.tmp-*' 2>/dev/null)" ] || fail "$2 left temporaries: $(find "$1" -name '*.tmp-*' | head -3)"; }

# A running server: start_serve LOG ARGS...; sets port.
start_serve() {
  local log=$1
  shift
  "$patchwork" serve --port 0 --root-level 6 --threads 2 "${world[@]}" "$@" >"$log" 2>&1 &
  serve_pid=$!
  pids+=("$serve_pid")
  for _ in $(seq 100); do grep -q '^listening on' "$log" 2>/dev/null && break; sleep 0.1; done
  port=$(sed -nE 's|^listening on http://127.0.0.1:([0-9]+)/$|\1|p' "$log" | head -1)
  [ -n "$port" ] || fail "serve did not start: $(cat "$log")"
}
stop_serve() { kill -TERM "$serve_pid"; wait "$serve_pid" || true; }
# The level-0 tile paths of the region under root level 6, as the server's tileset names them.
tile_paths() {
  local id
  id=$(curl -s "http://127.0.0.1:$port/tileset.json" | python3 -c 'import json, sys; print(json.load(sys.stdin)["root"]["content"]["uri"].split("/{level}")[0])')
  python3 -c "
import sys
x0, x1, z0, z1 = (int(v) for v in sys.argv[1].replace(',', ':').split(':'))
for z in range(z0, z1 + 1):
    for x in range(x0, x1 + 1): print('/$id/6/%d/%d.glb' % (x + 32, 31 - z))" "$1"
}
# fetch_all DIR: every tile of tiles.txt into DIR/<n>.glb with its ETag in DIR/<n>.etag; all 200.
fetch_all() {
  mkdir -p "$1"
  local n=0 status
  while read -r path; do
    n=$((n + 1))
    status=$(curl -s --max-time 30 -o "$1/$n.glb" -D "$1/$n.h" -w '%{http_code}' "http://127.0.0.1:$port$path")
    [ "$status" = 200 ] || fail "$path: status $status"
    grep -i '^etag:' "$1/$n.h" | tr -d '\r' >"$1/$n.etag"
  done <tiles.txt
}

echo "== a read-only cache"
mkdir ro
"$patchwork" bake --region -2:1,-2:1 --cache ro/world.db "${world[@]}" --quiet >/dev/null
before=$(sha256sum ro/world.db)
read_only ro
start_serve serve-ro.log --cache ro/world.db
grep -q "cache 'ro/world.db' cannot be written (Read-only file system): serving what it holds" serve-ro.log ||
  fail "serve did not say it serves a read-only cache without write-back: $(head -3 serve-ro.log)"
tile_paths "$region" >tiles.txt
fetch_all ro-tiles  # 16 of them from the cache, 48 built and not written back
stop_serve
grep -q ' 0 written back' serve-ro.log || fail "serve wrote back into a read-only cache: $(tail -1 serve-ro.log)"
[ "$(sha256sum ro/world.db)" = "$before" ] || fail "the read-only cache changed"
ok "serve serves a read-only cache ($(wc -l <tiles.txt) tiles, 200 each) without write-back, and says so"
for cmd in "bake --region $region --cache ro/world.db" "cache merge ro/merged.db ro/world.db" \
           "export --format 3dtiles --region 0:0,0:0 --out ro/site" "export --region 0:0,0:0 --out ro/obj"; do
  rc=0
  case $cmd in cache*) opts=() ;; *) opts=("${world[@]}") ;; esac
  out=$("$patchwork" $cmd "${opts[@]}" 2>&1) || rc=$?
  [ "$rc" = 1 ] || fail "$cmd on a read-only file system exited $rc: $out"
  grep -q "ro/" <<<"$out" && grep -q "Read-only file system" <<<"$out" || fail "$cmd: the message does not name the file and the cause: $out"
  ok "$cmd refused: $(tail -1 <<<"$out" | cut -c1-110)"
done
[ "$(sha256sum ro/world.db)" = "$before" ] || fail "a refused command changed the read-only cache"

echo "== a full disk"
region=-8:7,-8:7  # 256 small tiles: about 660 KB of cache
"$patchwork" bake --region $region --cache whole.db "${world[@]}" --quiet >/dev/null
small_disk full 400k
rc=0
out=$("$patchwork" bake --region $region --cache full/world.db "${world[@]}" --quiet 2>&1) || rc=$?
[ "$rc" = 1 ] || fail "bake on a full disk exited $rc: $out"
grep -q "full/world.db" <<<"$out" && grep -Eiq "full|No space" <<<"$out" || fail "bake on a full disk: $out"
# (verify exits 1 for the tiles the bake did not get to; every stored tile must be good)
good_only full/world.db "the cache a full disk stopped"
kept=$(sqlite3 full/world.db 'SELECT count(*) FROM tiles')
[ "$kept" -gt 0 ] || fail "the bake on a 400 KB disk committed no tile"
grow full 64m
"$patchwork" bake --region $region --cache full/world.db "${world[@]}" --quiet >/dev/null || fail "the bake with space failed"
[ "$(rows full/world.db)" = "$(rows whole.db)" ] || fail "the resumed bake differs from an uninterrupted one"
ok "bake stopped by a full disk ($kept tiles kept, verified; $(tail -1 <<<"$out" | cut -c1-80)) resumes to the same rows"
for format in obj gltf 3dtiles; do
  small_disk "out-$format" 48k
  extra=()
  [ "$format" != 3dtiles ] || extra=(--quiet)
  rc=0
  out=$("$patchwork" export --format $format --region $region --out "out-$format/x" "${extra[@]}" "${world[@]}" 2>&1) || rc=$?
  [ "$rc" = 1 ] || fail "export --format $format on a full disk exited $rc: $out"
  grep -q "out-$format/" <<<"$out" && grep -Eiq "No space|disk full" <<<"$out" || fail "export --format $format on a full disk: $out"
  no_temporaries "out-$format" "export --format $format"
  if [ "$format" = 3dtiles ]; then
    grow "out-$format" 64m
    "$patchwork" export --format 3dtiles --region $region --out "out-$format/x" --quiet "${world[@]}" >/dev/null || fail "the export with space failed"
    "$patchwork" export --verify "out-$format/x" >/dev/null || fail "the resumed export does not verify"
  else
    [ -z "$(find "out-$format" -type f)" ] || fail "export --format $format left files on a full disk: $(find "out-$format" -type f | head -3)"
  fi
  ok "export --format $format stopped by a full disk with the file named, nothing half-written$([ $format = 3dtiles ] && echo ', resumed and verified')"
done
small_disk merge 48k
rc=0
out=$("$patchwork" cache merge merge/merged.db whole.db 2>&1) || rc=$?
[ "$rc" = 1 ] && grep -q "merge/merged.db" <<<"$out" || fail "cache merge onto a full disk exited $rc: $out"
[ -z "$(find merge -type f)" ] || fail "cache merge left files on a full disk: $(find merge -type f)"
ok "cache merge onto a full disk refused with nothing left: $(tail -1 <<<"$out" | cut -c1-90)"
small_disk serve-full 100k
start_serve serve-full.log --cache serve-full/world.db
tile_paths "$region" >tiles.txt
fetch_all full-tiles
sleep 1  # the write-back's next batch
fetch_all full-tiles-again
stop_serve
reports=$(grep -c 'cannot write back to the cache' serve-full.log || true)
[ "$reports" = 1 ] || fail "serve on a full disk reported the write failure $reports times: $(grep 'cannot write' serve-full.log | head -3)"
grep -q 'No space\|disk is full' serve-full.log || fail "serve on a full disk did not say why it cannot write back"
good_only serve-full/world.db "serve's cache on a full disk"
for f in full-tiles/*.glb; do cmp -s "$f" "full-tiles-again/$(basename "$f")" || fail "serve on a full disk changed $f"; done
ok "serve on a full disk kept answering ($(wc -l <tiles.txt) tiles twice, the same bytes), reported it once, and its cache verifies"

echo "== kill -9 of serve in the middle of write-back"
start_serve serve-kill.log --cache kill.db
tile_paths -16:15,-16:15 >tiles.txt
fetch_all kill-before &
fetcher=$!
pids+=("$fetcher")
# Killed once the write-back has committed some tiles but not all.
for _ in $(seq 300); do
  n=$(sqlite3 kill.db 'SELECT count(*) FROM tiles' 2>/dev/null || echo 0)
  [ "${n:-0}" -gt 64 ] && break
  sleep 0.05
done
kill -9 "$serve_pid"
wait "$serve_pid" 2>/dev/null || true
wait "$fetcher" 2>/dev/null || true
good_only kill.db "the cache after kill -9 of serve"
stored=$(sqlite3 kill.db 'SELECT count(*) FROM tiles')
fetched=$(find kill-before -name '*.etag' -size +0 | wc -l)
start_serve serve-restart.log --cache kill.db
head -n "$fetched" tiles.txt >fetched.txt
mv fetched.txt tiles.txt
fetch_all kill-after
stop_serve
lost=0
for e in kill-before/*.etag; do
  [ -s "$e" ] || continue
  n=$(basename "$e" .etag)
  cmp -s "kill-before/$n.glb" "kill-after/$n.glb" && cmp -s "$e" "kill-after/$n.etag" || lost=$((lost + $(stat -c %s "kill-before/$n.glb")))
done
[ "$lost" = 0 ] || fail "after kill -9 and a restart, $lost bytes of tiles came back different"
ok "kill -9 of serve mid write-back ($stored tiles stored): the cache verifies, $fetched tiles come back with the same bytes and ETags"

echo "== SIGINT and SIGTERM during bake and export"
for sig in INT TERM; do
  want=$([ $sig = INT ] && echo 130 || echo 143)
  "$patchwork" bake --region -16:15,-16:15 --cache "sig-$sig.db" "${world[@]}" --quiet >"bake-$sig.log" 2>&1 &
  p=$!
  for _ in $(seq 200); do [ -e "sig-$sig.db" ] && [ "$(sqlite3 "sig-$sig.db" 'SELECT count(*) FROM tiles' 2>/dev/null || echo 0)" -gt 0 ] && break; sleep 0.05; done
  kill -$sig $p
  rc=0
  wait $p || rc=$?
  [ "$rc" = "$want" ] || fail "bake stopped by SIG$sig exited $rc, not $want: $(cat "bake-$sig.log")"
  "$patchwork" bake --region -16:15,-16:15 --cache "sig-$sig.db" "${world[@]}" --quiet >/dev/null
  [ -n "${whole16:-}" ] || { "$patchwork" bake --region -16:15,-16:15 --cache whole16.db "${world[@]}" --quiet >/dev/null; whole16=$(rows whole16.db); }
  [ "$(rows "sig-$sig.db")" = "$whole16" ] || fail "the bake rerun after SIG$sig differs from an uninterrupted one"
  ok "bake stopped by SIG$sig exits $want; the rerun gives an uninterrupted bake's rows"
  "$patchwork" export --format 3dtiles --region -16:15,-16:15 --levels 0:1 --out "site-$sig" --threads 1 --quiet "${world[@]}" >"export-$sig.log" 2>&1 &
  p=$!
  for _ in $(seq 200); do grep -qs '\.glb$' "site-$sig/manifests/shard-0-of-1.txt" && break; sleep 0.05; done
  kill -$sig $p
  rc=0
  wait $p || rc=$?
  [ "$rc" = "$want" ] || fail "export stopped by SIG$sig exited $rc, not $want: $(cat "export-$sig.log")"
  no_temporaries "site-$sig" "export stopped by SIG$sig"
  "$patchwork" export --format 3dtiles --region -16:15,-16:15 --levels 0:1 --out "site-$sig" --quiet "${world[@]}" >/dev/null
  [ -d site-whole ] || "$patchwork" export --format 3dtiles --region -16:15,-16:15 --levels 0:1 --out site-whole --quiet "${world[@]}" >/dev/null
  diff -r -x manifests "site-$sig" site-whole >/dev/null || fail "the export rerun after SIG$sig differs from an uninterrupted one"
  ok "export stopped by SIG$sig exits $want with nothing half-written; the rerun gives an uninterrupted export's files"
done

echo "faults: $survived of $survived survived, 0 bytes lost"
