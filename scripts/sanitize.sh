#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer build of cloudsky (build-asan/, -DCSK_SANITIZE=ON),
# then the unit and GPU tests under it. Exits non-zero on any test failure or sanitizer
# finding. The GPU tests run on Mesa lavapipe with the Khronos validation layer, which are
# not instrumented: tests/sanitizers/lsan.supp silences leaks that are theirs (and the
# Vulkan loader's, LLVM's) only; nothing of cloudsky's own code is suppressed.
#   scripts/sanitize.sh            gcc (the default compiler)
#   CC=clang CXX=clang++ scripts/sanitize.sh
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
scripts/install-deps.sh
build_dir="${CSK_ASAN_BUILD_DIR:-build-asan}"

start=$(date +%s)
if [[ ! -f "$build_dir/build.ninja" ]]; then
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCSK_SANITIZE=ON -DCSK_BUILD_BENCH=OFF >/dev/null
fi
# Only what the unit and gpu labels run (headers_compile builds its objects itself).
cmake --build "$build_dir" --parallel "$(nproc)" --target csk_unit_tests csk_gpu_tests
echo "sanitize: build $(( $(date +%s) - start )) s"

# Sanitizer reports fail the test that produced them (non-zero exit), never just print.
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0:detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1:detect_odr_violation=0:exitcode=66"
export LSAN_OPTIONS="suppressions=$root/tests/sanitizers/lsan.supp:print_suppressions=0:exitcode=66"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:exitcode=67"

test_start=$(date +%s)
ctest --test-dir "$build_dir" -L 'unit|gpu' --output-on-failure --timeout 1500 -j "$(nproc)"
echo "sanitize: unit+gpu tests $(( $(date +%s) - test_start )) s (ASan+UBSan)"
