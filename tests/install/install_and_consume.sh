#!/usr/bin/env bash
# The install-then-consume test: installs an already-built cloudsky build tree into a
# temporary prefix, then builds the outside C project tests/install/consumer against that
# prefix alone, twice (find_package(cloudsky), then pkg-config), and runs both: each
# renders one frame headless (lavapipe on CI, the validation layer on when installed).
#   tests/install/install_and_consume.sh BUILD_DIR
# Environment: CMAKE (the cmake to use, default cmake), CC (default cc),
# CSK_KEEP_INSTALL_TMP=1 keeps the temporary folder. Exits non-zero on any failure.
set -euo pipefail

if [[ $# -ne 1 || ! -f "$1/CMakeCache.txt" ]]; then
  echo "usage: $0 BUILD_DIR (a configured and built cloudsky build tree)" >&2
  exit 2
fi
start=$(date +%s%N)
build=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
source_root=$(cd "$here/../.." && pwd)
cmake="${CMAKE:-cmake}"
cc="${CC:-cc}"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/cloudsky-install.XXXXXX")
[[ "$tmp" != "$source_root"/* ]] || { rm -rf "$tmp"; echo "TMPDIR must be outside the source tree" >&2; exit 2; }
if [[ "${CSK_KEEP_INSTALL_TMP:-0}" == 1 ]]; then
  echo "keeping $tmp"
else
  trap 'rm -rf "$tmp"' EXIT
fi
prefix="$tmp/prefix"
fail() { echo "install_consume: FAIL: $*" >&2; exit 1; }
step() { echo; echo "== $* ($(( ($(date +%s%N) - start) / 1000000 )) ms)"; }
# Runs a command with its output in a log, shown only when it fails.
quiet() {
  local log="$tmp/$1.log"; shift
  "$@" >"$log" 2>&1 || { cat "$log" >&2; fail "$* (log above)"; }
}

step "install $build into $prefix"
quiet install "$cmake" --install "$build" --prefix "$prefix"

# What was installed: the library, its headers and the two packages, nothing else.
(cd "$prefix" && find . \( -type f -o -type l \) -printf '%y %8s  %P\n' | sort -k3)
echo "installed: $(find "$prefix" \( -type f -o -type l \) | wc -l) files, $(du -sh "$prefix" | cut -f1)"
config=$(find "$prefix" -name cloudskyConfig.cmake -print -quit)
pc=$(find "$prefix" -name cloudsky.pc -print -quit)
[[ -n "$config" ]] || fail "no cloudskyConfig.cmake installed"
[[ -n "$pc" ]] || fail "no cloudsky.pc installed"
libdir=$(dirname "$(dirname "$pc")")
for header in cloudsky.h cloudsky.hpp cloudsky_vulkan.h cloudsky_metar.h cloudsky_reference.h cloudsky_shadow.glsl; do
  [[ -f "$prefix/include/cloudsky/$header" ]] || fail "include/cloudsky/$header not installed"
done
for f in "$(dirname "$config")"/cloudskyConfigVersion.cmake "$(dirname "$config")"/cloudskyTargets.cmake; do
  [[ -f "$f" ]] || fail "$(basename "$f") not installed"
done
[[ -e "$libdir/libcloudsky.so" || -e "$libdir/libcloudsky.a" ]] || fail "no libcloudsky in $libdir"
unexpected=$(cd "$prefix" && find . \( -type f -o -type l \) |
  grep -Ev '^\./(include/cloudsky/([^/]+\.hp?p?|cloudsky_shadow\.glsl)|lib[^/]*(/[^/]+-linux-[^/]+)?/(libcloudsky\.(so[.0-9]*|a)|cmake/cloudsky/[^/]+\.cmake|pkgconfig/cloudsky\.pc))$' || true)
[[ -z "$unexpected" ]] || fail "unexpected files installed: $unexpected"
# The package must not name the build or source tree, nor build-only targets.
if grep -rlF -e "$build" -e "$source_root" "$prefix" --include='*.cmake' --include='*.pc'; then
  fail "the installed packages name the build or source tree (files above)"
fi
if grep -nE 'csk_warnings|cloudsky_shader_headers|cloudsky_objects|glm' "$(dirname "$config")"/*.cmake; then
  fail "the exported targets need build-only targets (lines above)"
fi

step "configure and build the consumer with find_package(cloudsky), CMAKE_PREFIX_PATH=$prefix"
# The consumer's sources are copied out of the source tree; no package registry is read. Its C
# file is the minimal C99 host of the tests (tests/c_host/minimal_host.c: public headers only,
# 6 frames with 3 in flight, validation on), built here against the installed tree alone.
cp -r "$here/consumer" "$tmp/consumer"
cp "$source_root/tests/c_host/minimal_host.c" "$tmp/consumer/consumer.c"
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
quiet configure "$cmake" -S "$tmp/consumer" -B "$tmp/consumer-build" "${generator[@]}" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF
grep -E '^-- cloudsky ' "$tmp/configure.log"
found=$(sed -n 's/^cloudsky_DIR:PATH=//p' "$tmp/consumer-build/CMakeCache.txt")
[[ "$found" == "$prefix"/* ]] || fail "find_package(cloudsky) found $found, not the installed prefix"
quiet build "$cmake" --build "$tmp/consumer-build" -j 2
if grep -rlF -e "$build" -e "$source_root" "$tmp/consumer-build" --include='*.ninja' --include='*.make' \
     --include='*.txt' --include='*.rsp' --include=Makefile; then
  fail "the consumer's build names cloudsky's build or source tree (files above)"
fi

step "run the find_package consumer (no LD_LIBRARY_PATH: a shared libcloudsky is found through the RPATH)"
if [[ -f "$libdir/libcloudsky.so" ]]; then
  resolved=$(env -u LD_LIBRARY_PATH ldd "$tmp/consumer-build/consumer" | grep libcloudsky || true)
  echo "$resolved"
  [[ "$resolved" == *"$prefix"/* ]] || fail "the consumer does not load the installed libcloudsky"
fi
env -u LD_LIBRARY_PATH "$tmp/consumer-build/consumer" || fail "the find_package consumer failed"

step "build the consumer with pkg-config"
command -v pkg-config >/dev/null || fail "pkg-config is not installed (scripts/install-deps.sh)"
static=()
[[ -f "$libdir/libcloudsky.so" ]] || static=(--static)
flags=$(PKG_CONFIG_PATH="$libdir/pkgconfig" pkg-config "${static[@]}" --cflags --libs cloudsky) ||
  fail "pkg-config cloudsky"
echo "pkg-config ${static[*]:+${static[*]} }--cflags --libs cloudsky ($(PKG_CONFIG_PATH="$libdir/pkgconfig" pkg-config --modversion cloudsky)): $flags"
# shellcheck disable=SC2086 # the flags are words
quiet pkg-config-build "$cc" -std=c99 -Wall -Wextra -Werror -pedantic "$tmp/consumer/consumer.c" \
  -o "$tmp/consumer-pc" $flags -lvulkan -lm
LD_LIBRARY_PATH="$libdir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" "$tmp/consumer-pc" || fail "the pkg-config consumer failed"

step "install_consume: PASSED"
