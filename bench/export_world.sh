#!/usr/bin/env bash
# A static 3D Tiles export of the whole default root (512 x 512 level-0 tiles, 131 km across,
# every level under it, 0-8: 349,524 tiles) beside a `bake` of the same region and levels in
# the same run:
# wall time, tiles/s, peak RSS, and the export's size per level; then, on a smaller region, two
# shards one after the other against one unsharded run, and the shards' directory compared
# with the single run's, file for file. Not in CI (about 25 minutes on two cores, 15 GB of disk).
#   bench/export_world.sh [BUILD_DIR] [THREADS] [REGION] [LEVELS]
#   (default build, 2, -256:255,-256:255, 0:8)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
threads=${2:-2}
region=${3:--256:255,-256:255}
levels=${4:-0:8}
patchwork="$build/patchwork"
work=$(mktemp -d "${TMPDIR:-/tmp}/pw-export-bench.XXXXXX")
trap 'rm -rf "$work"' EXIT

# Runs a command under GNU time; prints its output's first line and "wall_s peak_rss_mib".
timed() {
  local name=$1
  shift
  /usr/bin/time -f "%e %M" -o "$work/$name.time" "$@" >"$work/$name.out" 2>"$work/$name.err" ||
    { cat "$work/$name.err" >&2; exit 1; }
  read -r wall rss_kb <"$work/$name.time"
  echo "$name: $(head -1 "$work/$name.out")"
  echo "$name: wall $wall s, peak RSS $((rss_kb / 1024)) MiB"
}

echo "== region $region, levels $levels, $threads threads ($(nproc) cores)"
timed export "$patchwork" export --format 3dtiles --region "$region" --levels "$levels" --threads "$threads" --quiet --out "$work/site"
export_wall=$wall
timed bake "$patchwork" bake --region "$region" --levels "$levels" --threads "$threads" --cache "$work/world.db" --quiet
bake_wall=$wall
rm -f "$work/world.db"
tiles=$(grep -oE '^exported [0-9]+' "$work/export.out" | grep -oE '[0-9]+')
python3 - "$tiles" "$bake_wall" "$export_wall" <<'PY'
import sys
tiles, bake, export = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
print(f"tiles {tiles}: bake {tiles / bake:.0f} tiles/s, export {tiles / export:.0f} tiles/s ({100 * bake / export:.0f}% of bake)")
PY
echo "== the export's size per level (tiles, MiB, mean KiB a tile)"
content=$(ls "$work/site/tiles")
for d in $(ls "$work/site/tiles/$content" | sort -n); do
  n=$(find "$work/site/tiles/$content/$d" -type f | wc -l)
  kib=$(du -sk --apparent-size "$work/site/tiles/$content/$d" | cut -f1)
  echo "depth $d: $n tiles, $((kib / 1024)) MiB, $((kib / n)) KiB a tile"
done
echo "subtrees: $(find "$work/site/subtrees" -type f | wc -l) files, $(du -sk --apparent-size "$work/site/subtrees" | cut -f1) KiB;" \
  "whole directory $(du -sm --apparent-size "$work/site" | cut -f1) MiB"
timed verify "$patchwork" export --verify "$work/site" --threads "$threads"
rm -rf "$work/site"

# Two shards one after the other against one run: a 128 x 128 region, levels 0-7.
small=-64:63,-64:63
small_levels=0:7
timed one "$patchwork" export --format 3dtiles --region "$small" --levels "$small_levels" --threads "$threads" --quiet --out "$work/one"
one_wall=$wall
timed shard0 "$patchwork" export --format 3dtiles --region "$small" --levels "$small_levels" --threads "$threads" --quiet --shard 0/2 --out "$work/two"
s0=$wall
timed shard1 "$patchwork" export --format 3dtiles --region "$small" --levels "$small_levels" --threads "$threads" --quiet --shard 1/2 --out "$work/two"
s1=$wall
python3 -c "import sys; one, s0, s1 = map(float, sys.argv[1:]); print(f'two shards: {s0:.2f} + {s1:.2f} = {s0 + s1:.2f} s against one run {one:.2f} s ({100 * (s0 + s1) / one - 100:+.1f}%)')" \
  "$one_wall" "$s0" "$s1"
diff -r -x manifests "$work/one" "$work/two" >/dev/null && echo "two shards: the same files as one run" ||
  { echo "two shards: the files differ from one run" >&2; exit 1; }
