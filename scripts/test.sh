#!/usr/bin/env bash
# Quick start 2: installs what is missing, builds, and runs every test (unit, GPU on
# lavapipe with the Khronos validation layer, command line), then the sanitizer build
# (scripts/sanitize.sh), the thread test under ThreadSanitizer (scripts/tsan.sh) and a short
# fuzzing run (scripts/fuzz.sh), and last the Python package (bindings/python: pip install
# into a fresh virtual environment, then its pytest suite). Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
start=$(date +%s)
ctest --test-dir build --output-on-failure --timeout 1500 -j 2
echo "test suite: $(( $(date +%s) - start )) s"
# Robustness: the unit and GPU tests again under ASan+UBSan, the thread test under
# ThreadSanitizer, then 20 s of each fuzz target.
step=$(date +%s)
scripts/sanitize.sh
echo "sanitizer suite: $(( $(date +%s) - step )) s"
step=$(date +%s)
scripts/tsan.sh
echo "thread sanitizer: $(( $(date +%s) - step )) s"
step=$(date +%s)
scripts/fuzz.sh --seconds 20
echo "fuzzing: $(( $(date +%s) - step )) s"
# The Python package: a fresh virtual environment in build/pyenv, `pip install` of
# bindings/python (scikit-build-core builds libcloudsky and the shim), then its tests on
# lavapipe (they compare with build/'s cloudsky-sim).
step=$(date +%s)
rm -rf build/pyenv
python3 -m venv build/pyenv
CMAKE_BUILD_PARALLEL_LEVEL="$(nproc)" build/pyenv/bin/pip install --quiet "./bindings/python[dataset]" pytest OpenEXR
echo "python package install: $(( $(date +%s) - step )) s"
CLOUDSKY_SIM="$PWD/build/sample_sim/cloudsky-sim" build/pyenv/bin/pytest bindings/python/tests
echo "python package: $(( $(date +%s) - step )) s"
