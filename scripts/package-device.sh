#!/usr/bin/env bash
# Collects what a run on the GPU machine needs into .devbin/ (git-ignored): the benchmark,
# the GPU tests, the thread test, the C host, cloudsky-sim and libcloudsky, with the shared libraries it needs that the GPU machine lacks,
# and the Khronos validation layer (so that NVIDIA runs are validated too). The Vulkan loader
# itself comes from .gl/ (../shared/device/prepare-vulkan-loaders.sh).
#   scripts/package-device.sh [--base DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
rm -rf .devbin && mkdir -p .devbin/lib .devbin/layers
cp build/bench/cloudsky-bench build/tests/csk_gpu_tests build/tests/csk_thread_tests build/tests/csk_c_host \
  build/sample_sim/cloudsky-sim .devbin/
# libcloudsky itself (shared by default), under its SONAME.
soname=$(objdump -p build/libcloudsky/libcloudsky.so | awk '/SONAME/ {print $2}')
cp -L build/libcloudsky/libcloudsky.so ".devbin/lib/$soname"
# Non-system shared libraries of cloudsky-sim (OpenEXR and friends, tinygltf, GLFW: loaded
# even headless, where it opens no display, with the X11 client libraries it links).
ldd build/sample_sim/cloudsky-sim | awk '/=>/ {print $3}' | grep -E 'OpenEXR|Imath|Ilm|Iex|tinygltf|libstb|libglfw|libX11|libxcb|libXau|libXdmcp|libbsd|libmd|meshoptimizer|draco|webp|sharpyuv' | xargs -r -I{} cp {} .devbin/lib/
# --base DIR: also the benchmark and library of another build (the baseline of a comparison,
# e.g. a worktree of an earlier commit built into DIR/build), into .devbin/base/.
if [[ "${1:-}" == "--base" && -n "${2:-}" ]]; then
  mkdir -p .devbin/base/lib
  cp "$2/build/bench/cloudsky-bench" .devbin/base/
  base_soname=$(objdump -p "$2/build/libcloudsky/libcloudsky.so" | awk '/SONAME/ {print $2}')
  cp -L "$2/build/libcloudsky/libcloudsky.so" ".devbin/base/lib/$base_soname"
fi
cp /usr/lib/x86_64-linux-gnu/libVkLayer_khronos_validation.so .devbin/layers/
sed 's|"library_path": *"[^"]*"|"library_path": "./libVkLayer_khronos_validation.so"|' \
  /usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json > .devbin/layers/VkLayer_khronos_validation.json
du -sh .devbin
