#!/usr/bin/env bash
# Configures (once) and builds cloudsky into build/ (or $CSK_BUILD_DIR), Release by default.
# Extra arguments go to CMake's configure step, e.g. scripts/build.sh -DCSK_SANITIZE=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${CSK_BUILD_DIR:-build}"
if [[ ! -f "$build_dir/build.ninja" || $# -gt 0 ]]; then
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${CSK_BUILD_TYPE:-Release}" "$@" >/dev/null
fi
cmake --build "$build_dir" --parallel "$(nproc)"
