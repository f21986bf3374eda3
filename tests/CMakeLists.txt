# Tests. Labels: unit (no GPU), gpu (lavapipe or any Vulkan device, validation layer on:
# any validation message fails), integration (the cloudsky-sim command line).
find_package(GTest REQUIRED)
find_package(OpenEXR REQUIRED)

# The public headers compile as C99 and C++17 with every warning an error.
add_library(csk_header_test_c99 OBJECT headers/headers_c99.c)
target_link_libraries(csk_header_test_c99 PRIVATE cloudsky)
set_target_properties(csk_header_test_c99 PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(csk_header_test_c99 PRIVATE -Wall -Wextra -Werror -pedantic)
add_library(csk_header_test_cpp17 OBJECT headers/headers_cpp17.cpp)
target_link_libraries(csk_header_test_cpp17 PRIVATE cloudsky)
target_compile_options(csk_header_test_cpp17 PRIVATE -Wall -Wextra -Werror -pedantic)
# A test that fails when the header objects are stale or missing: building them is the test.
add_test(NAME headers_compile
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target csk_header_test_c99 csk_header_test_cpp17)
set_tests_properties(headers_compile PROPERTIES LABELS unit)
# A test that fails when a document, the header (its version macros and change list) or a
# binding's version is behind the library's (project() in the top CMakeLists.txt).
add_test(NAME docs_versions COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_versions.py ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_versions PROPERTIES LABELS unit)

# White-box unit tests link the library's objects statically (cloudsky_internal), plus the
# sample's camera conventions (compiled in: csk_host would bring the shared library too).
add_executable(csk_unit_tests
  unit/test_settings.cpp
  unit/test_model.cpp
  unit/test_frame_setup.cpp
  unit/test_metar.cpp
  unit/test_metar_corpus.cpp
  unit/test_lighting.cpp
  ${PROJECT_SOURCE_DIR}/sample_sim/host/camera.cpp)
target_link_libraries(csk_unit_tests PRIVATE cloudsky_internal GTest::gtest_main csk_warnings)
target_compile_definitions(csk_unit_tests PRIVATE CSK_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
# The terms against Mitsuba's multiple scattering (issue 28: eight reference renders in
# double, 47 s of CPU: 24 s on two idle cores) run as their own test, beside the others under
# `ctest -j`.
set(csk_truth_terms
    "Lighting.OctavesMatchMitsubaMultipleScatteringOfTheSunAlone:Lighting.AmbientMatchesMitsubaLitByTheSkyAndGroundAlone:Lighting.ReferenceMatchesMitsubaLitBySunSkyAndGround")
if(CSK_SANITIZE)
  # The long numeric checks (the reference against Mitsuba, the slab's energy, the lighting
  # terms and models: reference renders in double, 30 times slower instrumented; the METAR
  # coverage table against the model's density) take minutes under the sanitizers; the plain
  # build runs them, and the code they run is exercised here by the other reference and
  # METAR tests (the lighting chain's refusals by a test of their own).
  add_test(NAME unit COMMAND csk_unit_tests
           --gtest_filter=-Lighting.ReferenceMatchesMitsubaSingleScattering:Lighting.SlabConservesEnergyWithinTheApproximationsBound:Lighting.ReferenceTermsAloneSumToBothAndTheColumnModelsDarkenDecks:Metar.CoverageTableMatchesTheCloudModel:${csk_truth_terms})
else()
  add_test(NAME unit COMMAND csk_unit_tests --gtest_filter=-${csk_truth_terms})
  add_test(NAME unit_mitsuba_terms COMMAND csk_unit_tests --gtest_filter=${csk_truth_terms})
  set_tests_properties(unit_mitsuba_terms PROPERTIES LABELS unit TIMEOUT 600)
endif()
set_tests_properties(unit PROPERTIES LABELS unit)
# The sample's glTF loader and default scene (no GPU).
find_package(nlohmann_json REQUIRED)
add_executable(csk_gltf_tests unit/test_gltf.cpp unit/test_gltf_corpus.cpp)
target_link_libraries(csk_gltf_tests PRIVATE csk_scene nlohmann_json::nlohmann_json GTest::gtest_main csk_warnings)
add_test(NAME unit_gltf COMMAND csk_gltf_tests)
set_tests_properties(unit_gltf PROPERTIES LABELS unit)
# The glTF corpus (tests/data/gltf: public sample files and generated cases, README.md):
# every case loads or is refused with its message (cases.tsv).
target_compile_definitions(csk_gltf_tests PRIVATE CSK_GLTF_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/data/gltf")
# Writes tests/data/gltf/generated/ (not built by default; its output is committed).
# The encoders are those of the decoders' packages (sample_sim/CMakeLists.txt requires them).
find_package(meshoptimizer CONFIG REQUIRED)
find_package(draco CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(WEBP REQUIRED IMPORTED_TARGET libwebp)
add_executable(csk_gltf_corpus_generator EXCLUDE_FROM_ALL data/gltf/make_generated_cases.cpp)
target_link_libraries(csk_gltf_corpus_generator PRIVATE nlohmann_json::nlohmann_json meshoptimizer::meshoptimizer
                      draco::draco PkgConfig::WEBP stb)
# The command-line parser of cloudsky-sim, over the public library.
add_executable(csk_cli_unit_tests unit/test_cli.cpp unit/test_flight.cpp)
target_link_libraries(csk_cli_unit_tests PRIVATE csk_sim_core GTest::gtest_main csk_warnings)
add_test(NAME unit_cli COMMAND csk_cli_unit_tests)
set_tests_properties(unit_cli PROPERTIES LABELS unit)

add_executable(csk_gpu_tests
  gpu/gpu_environment.cpp
  gpu/test_render.cpp
  gpu/test_api_errors.cpp
  gpu/test_api_contract.cpp
  gpu/test_temporal.cpp
  gpu/test_scene.cpp
  gpu/test_weather.cpp
  gpu/test_reference_match.cpp
  gpu/test_tone_map.cpp
  gpu/test_speed.cpp
  gpu/test_cloud_shadow.cpp
  gpu/test_layers.cpp)
target_link_libraries(csk_gpu_tests PRIVATE cloudsky cloudsky_model_cpu csk_host csk_tone_map csk_sim_core GTest::gtest
                      csk_warnings)
# CSK_GPU_TEST_EXCLUDE: further tests the `gpu` test leaves out (a gtest negative pattern list,
# `A.*:B.C`); scripts/sanitize.sh leaves out those that compare shader outputs over many frames
# or variants, which run no host code the others do not.
set(CSK_GPU_TEST_EXCLUDE "" CACHE STRING "GPU tests the `gpu` CTest test leaves out (gtest patterns, ':'-separated)")
if(CSK_GPU_TEST_EXCLUDE)
  set(csk_gpu_filter "-ReferenceMatch.*:${CSK_GPU_TEST_EXCLUDE}")
else()
  set(csk_gpu_filter "-ReferenceMatch.*")
endif()
# CSK_GPU_TEST_SHARDS: the `gpu` test as that many CTest tests (gtest's sharding), so that
# `ctest -j` runs them side by side; scripts/sanitize.sh takes 2 (instrumented host code is
# single-threaded, and the GPU tests were its critical path).
set(CSK_GPU_TEST_SHARDS 1 CACHE STRING "CTest tests the `gpu` test is split into (gtest shards)")
if(CSK_GPU_TEST_SHARDS GREATER 1)
  math(EXPR csk_last_shard "${CSK_GPU_TEST_SHARDS} - 1")
  foreach(shard RANGE ${csk_last_shard})
    add_test(NAME gpu_shard_${shard} COMMAND csk_gpu_tests --gtest_filter=${csk_gpu_filter})
    set_tests_properties(gpu_shard_${shard} PROPERTIES LABELS gpu TIMEOUT 1200
                         ENVIRONMENT "GTEST_TOTAL_SHARDS=${CSK_GPU_TEST_SHARDS};GTEST_SHARD_INDEX=${shard}")
  endforeach()
else()
  add_test(NAME gpu COMMAND csk_gpu_tests --gtest_filter=${csk_gpu_filter})
  set_tests_properties(gpu PROPERTIES LABELS gpu TIMEOUT 1200)
endif()
# The GPU-versus-CPU accuracy validation runs as its own test, in parallel with the others.
add_test(NAME gpu_reference_match COMMAND csk_gpu_tests --gtest_filter=ReferenceMatch.*)
set_tests_properties(gpu_reference_match PROPERTIES LABELS gpu TIMEOUT 1200)

add_executable(csk_cli_tests integration/test_sim_cli.cpp)
target_link_libraries(csk_cli_tests PRIVATE csk_sim_core csk_scene nlohmann_json::nlohmann_json GTest::gtest_main
                      csk_warnings)
target_compile_definitions(csk_cli_tests PRIVATE CSK_SIM_PATH="$<TARGET_FILE:cloudsky-sim>"
                           CSK_GLTF_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/data/gltf")
add_test(NAME cli COMMAND csk_cli_tests)
set_tests_properties(cli PROPERTIES LABELS integration TIMEOUT 1200)

# The minimal C99 host (tests/c_host/minimal_host.c): written from the public headers
# alone, it owns its instance, device, image, command buffers and fences, renders 6 frames
# with 3 in flight, and fails on any validation message (sync validation on) or cloudsky
# error. It links the library as a C program would: nothing but cloudsky (shared by
# default) and the Vulkan loader for its own Vulkan calls.
add_executable(csk_c_host c_host/minimal_host.c)
set_target_properties(csk_c_host PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF LINKER_LANGUAGE C)
target_compile_options(csk_c_host PRIVATE -Wall -Wextra -Werror -pedantic)
target_link_libraries(csk_c_host PRIVATE cloudsky Vulkan::Vulkan m)
add_test(NAME c_host COMMAND csk_c_host)
set_tests_properties(c_host PROPERTIES LABELS gpu TIMEOUT 300)
# The lines a host writes because of cloudsky (a number to keep small; printed for the log).
add_test(NAME c_host_cloudsky_lines COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/c_host/count_cloudsky_lines.sh)
set_tests_properties(c_host_cloudsky_lines PROPERTIES LABELS unit)

# Threads: parallel recording of two views with a reader thread (also run under
# ThreadSanitizer by scripts/tsan.sh).
add_executable(csk_thread_tests gpu/gpu_environment.cpp threads/test_threads.cpp)
target_link_libraries(csk_thread_tests PRIVATE cloudsky csk_host GTest::gtest Threads::Threads csk_warnings)
add_test(NAME threads COMMAND csk_thread_tests)
set_tests_properties(threads PROPERTIES LABELS gpu TIMEOUT 600)

# Stress: the numerical matrix and the soak (lavapipe, validation with sync validation on).
add_executable(csk_stress_tests gpu/gpu_environment.cpp stress/test_stress.cpp stress/test_soak.cpp)
# cloudsky_model_cpu: the library's CPU formulas give the matrix its radiance bound.
target_link_libraries(csk_stress_tests PRIVATE cloudsky cloudsky_model_cpu csk_host GTest::gtest csk_warnings)
add_test(NAME stress_matrix COMMAND csk_stress_tests --gtest_filter=Stress.*)
add_test(NAME soak COMMAND csk_stress_tests --gtest_filter=Soak.*)
set_tests_properties(stress_matrix soak PROPERTIES LABELS stress TIMEOUT 1500)
# lavapipe marches the decks above a point unless told otherwise (Context::layer_shadow_map):
# the stress matrix takes the GPUs' way, so that the layer shadow map's frames are stressed and
# checked by synchronization validation too. (The soak marches: its walk changes the density's
# settings most frames, and each change makes the map whole again, 0.2-0.3 s a frame here.)
set_tests_properties(stress_matrix PROPERTIES ENVIRONMENT CLOUDSKY_LAYER_SHADOW_MAP=on)
# The column incidence (0.5.4's lighting) is in both: its column comes from each sample's
# density (csk_profile_column), which the extreme settings stress. The radiance bound holds
# with it: the octaves it changes still see an optical depth of at least zero and are scaled by
# at most 1.

# The benchmark harness runs and writes the JSON its contract promises (never rots).
if(CSK_BUILD_BENCH)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME bench_smoke COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/integration/check_bench_json.py
                                    $<TARGET_FILE:cloudsky-bench>)
  set_tests_properties(bench_smoke PROPERTIES LABELS integration TIMEOUT 600)
  if(TARGET cloudsky-vol-to-vdb)
    add_test(NAME density_export COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/density_export.sh
                                         $<TARGET_FILE:cloudsky-sim> $<TARGET_FILE:cloudsky-vol-to-vdb>)
    set_tests_properties(density_export PROPERTIES LABELS integration TIMEOUT 120)
  endif()
endif()

# Install-then-consume: installs this build tree into a temporary prefix, then builds an
# outside C project against the prefix alone (find_package(cloudsky), then pkg-config) and
# renders one frame with each (tests/install/install_and_consume.sh).
add_test(NAME install_consume
         COMMAND ${CMAKE_COMMAND} -E env CMAKE=${CMAKE_COMMAND} CC=${CMAKE_C_COMPILER}
                 bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_and_consume.sh ${CMAKE_BINARY_DIR})
set_tests_properties(install_consume PROPERTIES LABELS integration TIMEOUT 120)
