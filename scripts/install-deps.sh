#!/usr/bin/env bash
# Installs every build and test dependency from Debian 12 packages. Idempotent:
# only missing packages are installed. Needs root (or sudo without a password).
set -euo pipefail

packages=(
  # toolchain
  g++ cmake ninja-build pkg-config ccache clang-format clang-tidy clang libclang-rt-14-dev
  # simulation, ray casting, geometry and file formats
  libmujoco-dev libembree-dev libeigen3-dev libassimp-dev libopenexr-dev libpcl-dev libzip-dev
  # networks; OpenBLAS with pthreads, or LibTorch falls back to reference BLAS (~30x slower);
  # Gloo headers for distributed training through c10d
  libtorch-dev libopenblas0-pthread libgloo-dev
  # small libraries
  libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev libtbb-dev
  librandom123-dev libxxhash-dev libssl-dev libcairo2-dev
  # tests and benchmarks; headless Chromium renders the sweep report's page in its test
  libgtest-dev libgmock-dev libbenchmark-dev python3 python3-numpy chromium
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${#missing[@]} missing packages: ${missing[*]}"
if [ "$(id -u)" -eq 0 ]; then
  as_root=()
elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
  as_root=(sudo)
else
  echo "install-deps: not root and no password-less sudo. Run this once as root, then retry:" >&2
  echo "  apt-get update && apt-get install -y --no-install-recommends ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -q
"${as_root[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
