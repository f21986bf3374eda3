#!/usr/bin/env bash
# Quick start 2: installs what is missing, builds, and runs every test (unit, GPU on
# lavapipe with the Khronos validation layer, command line). Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
start=$(date +%s)
ctest --test-dir build --output-on-failure --timeout 1500 -j 2
echo "test suite: $(( $(date +%s) - start )) s"
