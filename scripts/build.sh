#!/usr/bin/env bash
# Installs dependencies, configures and builds into build/ (or $BML_BUILD_DIR).
# Extra arguments are passed to CMake's configure step.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BML_BUILD_DIR:-$root/build}"

bash "$root/scripts/install-deps.sh"

flags=(-G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo)
# CI treats warnings as errors.
if [ "${CI:-}" = "true" ]; then flags+=(-DBML_WERROR=ON); fi
if [ ! -f "$build/CMakeCache.txt" ] || [ $# -gt 0 ]; then
  cmake -S "$root" -B "$build" "${flags[@]}" "$@" >/dev/null
fi
cmake --build "$build" -j "$(nproc)"
