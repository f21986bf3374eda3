#!/usr/bin/env bash
# Installs the Debian 12 packages cloudsky needs to build and test, and only
# those that are missing. Non-interactive; uses sudo when not run as root.
#   scripts/install-deps.sh            build + test packages, clang and its sanitizer and
#                                      libFuzzer runtimes (scripts/fuzz.sh, scripts/sanitize.sh)
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers
  glslang-tools glslang-dev spirv-tools
  libglm-dev
  libtinygltf-dev nlohmann-json3-dev libstb-dev
  libmeshoptimizer-dev libdraco-dev libwebp-dev
  libopenexr-dev
  libglfw3-dev xvfb xauth libimgui-dev
  libopenvdb-dev libboost-dev
  libgtest-dev
  python3 python3-venv
  clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi

sudo=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
