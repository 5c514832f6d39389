#!/usr/bin/env bash
# Instructions per warm tile build, counted by cachegrind (valgrind): the count of 8 builds of a
# tile less the count of 4, over 4, so the process's start and the first (cold) build drop out.
# Unlike a time it does not drift with a shared machine's speed, so it resolves changes of a few
# percent that alternating timings on this project's VMs cannot; it is not a time (memory stalls
# do not count), so report it beside timings, not instead of them.
#
# usage: bench/tile_instructions.sh [BUILD_DIR] [LEVEL X Z ...]
#   default tiles: the median tile (-5, 5), the p95 tile (-6, 5), a lattice-line tile (-1, 0),
#   the mountain tile (-6, -5), and L4 (0, 0), L6 (1, 1), L8 (0, 0).
set -euo pipefail
build=${1:-build}
[ $# -gt 0 ] && shift
bin="$build/bench/tile_repeat"
[ -x "$bin" ] || { echo "tile_instructions: $bin not found (build the tile_repeat target)" >&2; exit 1; }
command -v valgrind >/dev/null || { echo "tile_instructions: valgrind not found (apt-get install valgrind)" >&2; exit 1; }
tiles=("$@")
[ ${#tiles[@]} -gt 0 ] || tiles=(0 -5 5  0 -6 5  0 -1 0  0 -6 -5  4 0 0  6 1 1  8 0 0)
[ $((${#tiles[@]} % 3)) -eq 0 ] || { echo "tile_instructions: tiles come as LEVEL X Z triples" >&2; exit 2; }

count() {  # instructions of one run of tile_repeat with these arguments
    valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file=/dev/null "$bin" "$@" 2>&1 >/dev/null |
        awk '/I *refs/ {gsub(",", "", $4); print $4}'
}
for ((k = 0; k < ${#tiles[@]}; k += 3)); do
    l=${tiles[k]} x=${tiles[k + 1]} z=${tiles[k + 2]}
    a=$(count "$l" "$x" "$z" 4)
    b=$(count "$l" "$x" "$z" 8)
    awk -v l="$l" -v x="$x" -v z="$z" -v a="$a" -v b="$b" \
        'BEGIN { printf "L%s (%s, %s)  %8.3f M instructions per warm build\n", l, x, z, (b - a) / 4 / 1e6 }'
done
