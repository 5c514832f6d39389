#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer with assertions on
# (Release builds compile the asserts out), in build-sanitize/. Any sanitizer report fails the
# run: UB reports are fatal (-fno-sanitize-recover), ASan aborts on the first error, and leaks
# are reported at exit (third-party leaks we cannot fix are listed in tests/sanitizer/lsan.supp).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DPATCHWORK_SANITIZE=ON -DPATCHWORK_BUILD_BENCH=OFF >/dev/null
cmake --build build-sanitize -j2
[ -d tests/gltf/node_modules/gltf-validator ] || npm ci --prefix tests/gltf --no-audit --no-fund --silent
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$PWD/tests/sanitizer/lsan.supp:print_suppressions=0"
ctest --test-dir build-sanitize --output-on-failure -j2 "$@"
