#!/usr/bin/env bash
# Quick start 1: installs what is missing, builds, and renders the embedded default scene
# (terrain, a mountain into the cloud layer, a runway, an aircraft) under the default
# weather headless at 1280x720: 32 frames (the 1/16 temporal pattern has given every pixel
# two samples of its own), the last written to out/demo.png and out/demo.exr, with per-pass
# GPU times.
# Extra arguments go to cloudsky-sim (e.g. scripts/demo.sh --preset ultra).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
mkdir -p out
exec build/sample_sim/cloudsky-sim --headless --width 1280 --height 720 --frames 32 \
  --out out/demo.png --out out/demo.exr --stats out/demo.json "$@"
