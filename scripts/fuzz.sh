#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang 14 with ASan + UBSan) in build-fuzz/ and runs each:
#   scripts/fuzz.sh                  30 s per target (what CI runs)
#   scripts/fuzz.sh --seconds N      N seconds per target
#   scripts/fuzz.sh --runs N         N executions per target (docs/testing.md: a 10 M run)
# Each target starts from its seed corpus (fuzz/corpus/<target>) and grows a working corpus in
# build-fuzz/corpus/. A crash, leak, timeout (10 s) or out-of-memory (2 GiB) fails the run and
# leaves the input in build-fuzz/artifacts/; the summary gives executions and findings per target.
set -euo pipefail
cd "$(dirname "$0")/.."
limit=(-max_total_time=30)
case "${1:-}" in
  --seconds) limit=(-max_total_time="$2") ;;
  --runs) limit=(-runs="$2") ;;
  "") ;;
  *) echo "usage: scripts/fuzz.sh [--seconds N | --runs N]" >&2; exit 2 ;;
esac
./scripts/setup.sh
CXX=clang++-14 cmake -S fuzz -B build-fuzz -G Ninja >/dev/null
cmake --build build-fuzz -j2
mkdir -p build-fuzz/artifacts
status=0
summary=()
for target in tile_decoder world_toml png_heightmap request_path http_request; do
  corpus=build-fuzz/corpus/$target
  mkdir -p "$corpus"
  log=build-fuzz/$target.log
  echo "fuzz: $target ${limit[*]}"
  rc=0
  build-fuzz/fuzz_$target "${limit[@]}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix=build-fuzz/artifacts/$target- "$corpus" "fuzz/corpus/$target" >"$log" 2>&1 || rc=$?
  runs=$(grep -oE 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -oE '[0-9]+$' || echo "?")
  if [ "$rc" -ne 0 ]; then
    status=1
    summary+=("$target: FAILED after $runs executions (see $log and build-fuzz/artifacts/)")
    tail -40 "$log"
  else
    summary+=("$target: $runs executions, 0 findings")
  fi
done
printf 'fuzz: %s\n' "${summary[@]}"
exit $status
