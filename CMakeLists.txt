cmake_minimum_required(VERSION 3.20)
project(cloudsky VERSION 0.2.2 LANGUAGES C CXX)

# Tests, the sample host and the benchmark are on by default only when cloudsky is the
# top-level project, so an engine that adds us with add_subdirectory() gets just the library.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(CSK_TOP_LEVEL ON)
else()
  set(CSK_TOP_LEVEL OFF)
endif()
option(CSK_BUILD_TESTS "Build the cloudsky tests" ${CSK_TOP_LEVEL})
option(CSK_BUILD_SAMPLE "Build cloudsky-sim, the sample flight-sim host" ${CSK_TOP_LEVEL})
option(CSK_BUILD_BENCH "Build cloudsky-bench" ${CSK_TOP_LEVEL})
option(CSK_WERROR "Treat warnings in cloudsky's own code as errors" ${CSK_TOP_LEVEL})
option(CSK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CSK_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; scripts/fuzz.sh)" OFF)
option(CSK_SHARED "Build libcloudsky as a shared library (OFF: static)" ON)
option(CSK_TSAN "Build with ThreadSanitizer (scripts/tsan.sh)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Warning flags for targets we own (never forced onto a host's targets).
add_library(csk_warnings INTERFACE)
# -Wno-missing-field-initializers: `VkFooInfo info{VK_STRUCTURE_TYPE_FOO}` zero-fills the rest
# on purpose, the idiom for Vulkan structs.
target_compile_options(csk_warnings INTERFACE -Wall -Wextra -pedantic
  $<$<COMPILE_LANGUAGE:CXX>:-Wno-missing-field-initializers>)
if(CSK_WERROR)
  target_compile_options(csk_warnings INTERFACE -Werror)
endif()

if(CSK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(CSK_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=thread)
endif()

find_package(Vulkan REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(shaders)
add_subdirectory(libcloudsky)
if(CSK_BUILD_SAMPLE OR CSK_BUILD_TESTS OR CSK_BUILD_BENCH)
  add_subdirectory(sample_sim)
endif()
if(CSK_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(CSK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CSK_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
