#!/usr/bin/env bash
# Quick start 1: installs what is missing, builds, and renders the default scene headless
# at 1280x720 to out/demo.png and out/demo.exr, printing the per-pass GPU times.
# Extra arguments go to cloudsky-sim (e.g. scripts/demo.sh --preset ultra).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
mkdir -p out
exec build/sample_sim/cloudsky-sim --headless --width 1280 --height 720 --frames 3 \
  --out out/demo.png --out out/demo.exr --stats out/demo.json "$@"
