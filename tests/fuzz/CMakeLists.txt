# libFuzzer targets (clang only; -DCSK_FUZZ=ON). scripts/fuzz.sh builds them into build-fuzz/
# and runs them. Each is built with -fsanitize=fuzzer,address,undefined; the code under test
# (cloudsky, and cloudsky-sim's command line) gets the same sanitizers and libFuzzer's
# coverage instrumentation, so the fuzzer is guided through the library, not just the harness.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CSK_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

set(csk_fuzz_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
foreach(target cloudsky_objects csk_host csk_sim_core csk_scene)
  if(TARGET ${target})
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link ${csk_fuzz_sanitizers}
      -fsanitize-coverage-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/coverage_ignorelist.txt
      -fsanitize-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/coverage_ignorelist.txt)
  endif()
endforeach()
# Whatever else links the instrumented library in this build tree links the runtimes too.
target_link_options(cloudsky INTERFACE -fsanitize=address,undefined)
target_link_options(cloudsky_internal INTERFACE -fsanitize=address,undefined)

function(csk_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${csk_fuzz_sanitizers})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${ARGN} csk_warnings)
endfunction()

csk_add_fuzzer(fuzz_settings cloudsky)
csk_add_fuzzer(fuzz_metar cloudsky)
# frame_setup.h is internal: the white-box library puts libcloudsky/src (and GLM, the
# shader interface) on the include path, as for the unit tests.
csk_add_fuzzer(fuzz_frame cloudsky_internal)
csk_add_fuzzer(fuzz_weather_update cloudsky_internal)
if(TARGET csk_sim_core)
  csk_add_fuzzer(fuzz_cli csk_sim_core)
  csk_add_fuzzer(fuzz_flight csk_sim_core)
  csk_add_fuzzer(fuzz_gltf csk_scene)
else()
  message(STATUS "fuzz_cli, fuzz_flight and fuzz_gltf need the sample's libraries (CSK_BUILD_SAMPLE or CSK_BUILD_TESTS): not built")
endif()
