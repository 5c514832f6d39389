#!/usr/bin/env bash
# Rebuilds the generator for arm64 (Debian multiarch + the cross g++) and checks the golden
# content hashes under qemu-user: the same table as x86-64 (tests/golden/tile_hashes.txt), bit
# for bit. Installs what is missing with apt-get; builds in build-arm64/.
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
dpkg --print-foreign-architectures | grep -qx arm64 || { $SUDO dpkg --add-architecture arm64; $SUDO apt-get update -qq; }
packages=(g++-aarch64-linux-gnu qemu-user libc6:arm64 libstdc++6:arm64 libtbb-dev:arm64 libgmp-dev:arm64 libmpfr-dev:arm64
          libtomlplusplus-dev:arm64 libcgal-dev:arm64 libboost-dev:arm64 libzstd-dev:arm64 libxxhash-dev:arm64
          libglm-dev pkg-config cmake ninja-build)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "golden-arm64: installing ${missing[*]}"
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
cmake -S . -B build-arm64 -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-linux-gnu.cmake \
  -DPATCHWORK_GENERATOR_ONLY=ON -DPATCHWORK_BUILD_TESTS=OFF -DPATCHWORK_BUILD_BENCH=OFF >/dev/null
cmake --build build-arm64 -j2 --target patchwork-golden
file build-arm64/tests/golden/patchwork-golden | grep -q "ARM aarch64" || { echo "golden-arm64: not an arm64 binary" >&2; exit 1; }
qemu-aarch64 -L /usr/aarch64-linux-gnu build-arm64/tests/golden/patchwork-golden --check tests/golden/tile_hashes.txt
