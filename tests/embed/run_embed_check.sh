#!/usr/bin/env bash
# Embedding check: installs the build's libraries and CMake package into a fresh
# prefix, builds examples/embed against the *installed* package with g++ and with clang, both
# at -O0 -ffp-contract=fast (flags the library itself never uses), and with g++ at
# -O2 -march=native -ffp-contract=fast (where FMA contraction really happens: at -O0 it does
# not, and x86-64's baseline has no FMA), and checks that every tile hash the consumer prints
# equals `patchwork tile`'s for the same tile.
#
# usage: run_embed_check.sh PATCHWORK_BINARY BUILD_DIR SOURCE_DIR OUT_DIR [SANITIZED]
#
# SANITIZED=1 (scripts/sanitize.sh's build): the installed libraries are instrumented by g++'s
# AddressSanitizer, whose runtime clang's cannot stand in for, so only the g++ consumers run.
set -euo pipefail
patchwork=$1 build=$2 source=$3 out=$4 sanitized=${5:-0}
mkdir -p "$out"
work="$(cd "$out" && pwd)/embed-check"
rm -rf "$work"
mkdir -p "$work"

cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
# Only the public headers are installed: no stage internals, no scratch types.
for internal in field_map det_math terrain_scratch scratch_vector border greedy_mesher; do
  if [ -e "$work/prefix/include/patchwork/$internal.hpp" ]; then
    echo "embed: internal header $internal.hpp was installed" >&2; exit 1
  fi
done

# The reference: patchwork tile's hash of each tile the example builds.
expected="$work/expected.txt"
: >"$expected"
for z in -2 -1 0 1 2; do
  for x in -2 -1 0 1 2; do
    hash=$("$patchwork" tile --x "$x" --z "$z" --json | sed -n 's/.*"hash": *"\([0-9a-f]\{16\}\)".*/\1/p')
    [ -n "$hash" ] || { echo "embed: no hash from patchwork tile --x $x --z $z" >&2; exit 1; }
    echo "0 $x $z $hash" >>"$expected"
  done
done

configs=("g++|-O0 -ffp-contract=fast" "clang++-14|-O0 -ffp-contract=fast" "g++|-O2 -march=native -ffp-contract=fast")
if [ "$sanitized" = 1 ]; then
  configs=("g++|-O0 -ffp-contract=fast" "g++|-O2 -march=native -ffp-contract=fast")
fi
n=0
for config in "${configs[@]}"; do
  cxx=${config%%|*} flags=${config#*|}
  n=$((n + 1))
  command -v "$cxx" >/dev/null || { echo "embed: $cxx not installed (scripts/setup.sh installs it)" >&2; exit 1; }
  dir="$work/build-$n-$cxx"
  cmake -S "$source/examples/embed" -B "$dir" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" \
        -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="$flags" \
        -DCMAKE_PREFIX_PATH="$work/prefix" >"$dir.configure.log" 2>&1 \
    || { cat "$dir.configure.log" >&2; echo "embed: configuring with $cxx failed" >&2; exit 1; }
  cmake --build "$dir" -v >"$dir.build.log" 2>&1 || { cat "$dir.build.log" >&2; echo "embed: building with $cxx failed" >&2; exit 1; }
  # The flags really reached the consumer's compile line.
  grep -q -- "$flags" "$dir.build.log" || { echo "embed: $cxx did not compile with $flags" >&2; exit 1; }
  "$dir/embed" >"$dir.out.txt"
  grep -v '^height ' "$dir.out.txt" >"$dir.hashes.txt" || true
  grep '^height ' "$dir.out.txt" >"$dir.heights.txt" || true
  if ! diff -u "$expected" "$dir.hashes.txt"; then
    echo "embed: tiles built by the consumer ($cxx $flags) differ from patchwork tile's" >&2
    exit 1
  fi
  # The heights at points in metres: the same bits from every consumer (the first is the reference).
  [ -s "$dir.heights.txt" ] || { echo "embed: the consumer ($cxx $flags) printed no heights" >&2; exit 1; }
  if [ $n -eq 1 ]; then
    cp "$dir.heights.txt" "$work/heights.txt"
  elif ! diff -u "$work/heights.txt" "$dir.heights.txt"; then
    echo "embed: heights from the consumer ($cxx $flags) differ from the first consumer's" >&2
    exit 1
  fi
  echo "embed: $cxx $flags: $(wc -l <"$dir.hashes.txt") tile hashes equal patchwork tile's, $(wc -l <"$dir.heights.txt") heights the first consumer's"
done
