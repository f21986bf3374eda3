#!/usr/bin/env bash
# Quick start 1: installs what is missing, builds, and flies the first 32 frames (0.53 s at
# 60 fps) of the shipped flight (--flight default: from behind the aircraft on the runway
# toward the cloud layer) over the embedded default scene (terrain, a mountain into the
# cloud layer, a runway, an aircraft) under the default weather, headless at 1280x720. The
# last frame goes to out/demo.png and out/demo.exr, the per-pass GPU times to the terminal
# and out/demo.json. (32 frames: the 1/16 temporal pattern has given every pixel two
# samples of its own.)
# Extra arguments go to cloudsky-sim (e.g. scripts/demo.sh --preset ultra). Without
# --headless, build/sample_sim/cloudsky-sim opens a window to fly in (README).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
mkdir -p out
exec build/sample_sim/cloudsky-sim --headless --width 1280 --height 720 --flight default --frames 32 \
  --out out/demo.png --out out/demo.exr --stats out/demo.json "$@"
