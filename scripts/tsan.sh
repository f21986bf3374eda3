#!/usr/bin/env bash
# ThreadSanitizer build of cloudsky (build-tsan/, -DCSK_TSAN=ON) and the thread test under
# it: two threads record two views of one context in parallel while a third reads timings,
# memory and settings and switches presets (tests/threads/test_threads.cpp). Any data race
# TSan sees in instrumented code (cloudsky, the test host) fails the run. Lavapipe and the
# validation layer are not instrumented: their own accesses are invisible to TSan, their
# locks are seen through its interceptors.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
build_dir="${CSK_TSAN_BUILD_DIR:-build-tsan}"
start=$(date +%s)
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCSK_TSAN=ON \
  -DCSK_BUILD_BENCH=OFF >/dev/null
cmake --build "$build_dir" --parallel "$(nproc)" --target csk_thread_tests
echo "tsan: build $(( $(date +%s) - start )) s"
export TSAN_OPTIONS="halt_on_error=1:exitcode=66:second_deadlock_stack=1:suppressions=$(pwd)/tests/sanitizers/tsan.supp${CSK_TSAN_OPTIONS:+:$CSK_TSAN_OPTIONS}"
"$build_dir/tests/csk_thread_tests" --gtest_brief=1
echo "tsan: thread test passed under ThreadSanitizer, no data race reported"
