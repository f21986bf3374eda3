#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer build of cloudsky (build-asan/, -DCSK_SANITIZE=ON),
# then the unit and GPU tests under it (less the shader-output comparisons and image-quality
# figures listed below). Exits non-zero on any test failure or sanitizer
# finding (ASan, LSan and UBSan all stop the test with a non-zero status).
#   scripts/sanitize.sh                      gcc (the default compiler)
#   CC=clang CXX=clang++ scripts/sanitize.sh
#
# The GPU tests run on Mesa lavapipe (and LLVM, which it JITs with) and the Khronos
# validation layer, which are not instrumented and which the Vulkan loader dlclose()s at
# vkDestroyInstance: their leaks would then be reported from "<unknown module>". So the
# test executables run with those libraries preloaded (kept mapped, so every frame names
# its library), and tests/sanitizers/lsan.supp suppresses leaks by those library names
# only. Nothing of cloudsky's own code is suppressed.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
scripts/install-deps.sh
build_dir="${CSK_ASAN_BUILD_DIR:-build-asan}"

# The library of a loader manifest (ICD or layer JSON), as the loader will dlopen it.
manifest_library() {
  [[ -f "$1" ]] && sed -n 's/.*"library_path"[[:space:]]*:[[:space:]]*"\([^"]*\)".*/\1/p' "$1" | head -n 1
}
preload=()
# gcc's sanitizer runtime is a shared library that must come first; clang links its own.
cxx="${CXX:-}"
[[ -n "$cxx" || ! -f "$build_dir/CMakeCache.txt" ]] ||
  cxx=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build_dir/CMakeCache.txt")
asan_runtime=$("${cxx:-c++}" -print-file-name=libasan.so)
[[ "$asan_runtime" == /* && -e "$asan_runtime" ]] && preload+=("$asan_runtime")
# The loader before the layer: the layer exports vkGetInstanceProcAddr too, and the first
# definition in the preload list is the one everyone binds to.
preload+=(libvulkan.so.1)
for manifest in /usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json \
                /usr/share/vulkan/icd.d/lvp_icd.*.json; do
  lib=$(manifest_library "$manifest" || true)
  [[ -n "$lib" ]] && preload+=("$lib")
done
# Only the test executables get the preload (ctest runs them through this "emulator");
# ctest, cmake and the compilers run by headers_compile do not.
emulator="env;LD_PRELOAD=$(IFS=:; echo "${preload[*]}")"

start=$(date +%s)
# Left out under ASan (they take 80 of the GPU suite's 230 s on lavapipe, 2.4 times that
# instrumented): shader outputs compared across fetch orders, sky tiles, temporal staging and
# march parts, and the 1000-frame random flight; their host code is the other tests'. Also the
# layer shadow map's image against the marched one and `reference` (three 64x36 renders, the
# last with the reference preset): its host code is the other layer-map tests'. And the image
# quality figures of the temporal pass, the scene's haze and silhouettes and the adaptive
# steps, and the ground's shadow against the reference with the sun high (the CPU reference's
# transmittance in double, 25 times slower instrumented: 47 of the suite's 535 s; the low sun's
# case runs the same code): 130 s more, whose host code the API, determinism and camera-cut
# tests run.
shader_only="Render.BatchedFetchesRenderTheSameImage:Render.SkyTilesRenderTheSameImage"
shader_only="$shader_only:TemporalStaging.StagedSamplesRenderTheSameImage:MarchParts.CutRaysRenderTheWholeRaysImage"
shader_only="$shader_only:Temporal.LongRandomFlightStaysFiniteAndBounded"
shader_only="$shader_only:Layers.TheLayerShadowMapShadowsTheDecksBelowAsTheMarchDoes"
shader_only="$shader_only:Temporal.StillCameraConverges:Temporal.ResolutionPatternsRefreshEveryPixelEveryFrame"
shader_only="$shader_only:Temporal.RotatingCameraLeavesNoSmearAtTheHorizon:Temporal.LateralFlightStaysCloseToReference"
shader_only="$shader_only:Scene.AerialPerspectiveHazesDistantGeometry:Scene.FlyingPastAMountainEdgeLeavesNoHalo"
shader_only="$shader_only:Scene.OccludedPixelsCostLittle:MarchParts.AdaptiveStepsStayAsCloseToTheReference"
shader_only="$shader_only:CloudShadow.GroundTransmittanceMatchesTheReferenceSunHigh"
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCSK_SANITIZE=ON \
  -DCSK_BUILD_BENCH=OFF "-DCMAKE_CROSSCOMPILING_EMULATOR=$emulator" "-DCSK_GPU_TEST_EXCLUDE=$shader_only" -DCSK_GPU_TEST_SHARDS=2 >/dev/null
# What the unit and gpu labels run (headers_compile builds its own objects).
cmake --build "$build_dir" --parallel "$(nproc)" --target csk_unit_tests csk_cli_unit_tests csk_gltf_tests csk_gpu_tests \
  csk_thread_tests csk_c_host
echo "sanitize: build $(( $(date +%s) - start )) s"

export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0:detect_stack_use_after_return=1:strict_string_checks=1:check_initialization_order=1:exitcode=66"
export LSAN_OPTIONS="suppressions=$root/tests/sanitizers/lsan.supp:print_suppressions=${CSK_PRINT_SUPPRESSIONS:-0}:exitcode=66"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:exitcode=67"

# gpu_reference_match's GPU-versus-CPU comparison (the CPU reference renderer at 10 m steps
# over seven views) takes 5 to 15 minutes under the sanitizers on two cores: by default it
# is replaced by that test's two CPU-only cases (about 40 s), the whole test runs with
# CSK_SANITIZE_REFERENCE=1. The reference renderer also runs instrumented in every input
# of fuzz_frame (scripts/fuzz.sh).
exclude=()
[[ "${CSK_SANITIZE_REFERENCE:-0}" == 1 ]] || exclude=(-E '^gpu_reference_match$')
test_start=$(date +%s)
ctest --test-dir "$build_dir" -L 'unit|gpu' "${exclude[@]}" --output-on-failure --timeout 1500 -j "$(nproc)"
if ((${#exclude[@]})); then
  env "LD_PRELOAD=$(IFS=:; echo "${preload[*]}")" "$build_dir/tests/csk_gpu_tests" \
    --gtest_filter='ReferenceMatch.CpuReference*' --gtest_brief=1
fi
echo "sanitize: unit + gpu tests under ASan+UBSan $(( $(date +%s) - test_start )) s"
