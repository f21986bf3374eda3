cmake_minimum_required(VERSION 3.20)
project(cloudsky VERSION 0.5.6 LANGUAGES C CXX)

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
# Install rules for the library, its headers, the CMake package and cloudsky.pc (never
# the tests, the sample or the benchmark). On under add_subdirectory() too: an engine
# that installs itself then ships the shared library it links.
option(CSK_INSTALL "Generate the install rules of libcloudsky and its packages" ON)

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

# ---- the installed packages: CMake (find_package(cloudsky)) and pkg-config ----------
if(CSK_INSTALL)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  set(csk_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/cloudsky)
  install(EXPORT cloudskyTargets NAMESPACE cloudsky:: DESTINATION ${csk_cmake_dir} COMPONENT Development)
  configure_package_config_file(cmake/cloudskyConfig.cmake.in
    ${PROJECT_BINARY_DIR}/cloudskyConfig.cmake INSTALL_DESTINATION ${csk_cmake_dir})
  # Before 1.0 a minor version may change struct layouts, and the library refuses headers
  # of another major.minor (CSK_ERROR_INCOMPATIBLE_VERSION): find_package(cloudsky 0.2)
  # must then accept 0.2.x only. From 1.0 on, a newer minor of the same major is fine.
  if(PROJECT_VERSION_MAJOR EQUAL 0)
    set(csk_compatibility SameMinorVersion)
  else()
    set(csk_compatibility SameMajorVersion)
  endif()
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/cloudskyConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY ${csk_compatibility})
  install(FILES ${PROJECT_BINARY_DIR}/cloudskyConfig.cmake ${PROJECT_BINARY_DIR}/cloudskyConfigVersion.cmake
    DESTINATION ${csk_cmake_dir} COMPONENT Development)

  # cloudsky.pc finds its prefix from where it lies (${pcfiledir}), so the installed
  # tree works under any prefix, `cmake --install --prefix` included.
  if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
    set(csk_pc_prefix "${CMAKE_INSTALL_PREFIX}")
  else()
    file(RELATIVE_PATH csk_pc_up "/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/")
    string(REGEX REPLACE "/$" "" csk_pc_up "${csk_pc_up}")
    set(csk_pc_prefix "\${pcfiledir}/${csk_pc_up}")
  endif()
  if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
    set(csk_pc_libdir "${CMAKE_INSTALL_LIBDIR}")
  else()
    set(csk_pc_libdir "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
  endif()
  if(IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
    set(csk_pc_includedir "${CMAKE_INSTALL_INCLUDEDIR}")
  else()
    set(csk_pc_includedir "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
  endif()
  if(CSK_SHARED)
    set(csk_pc_cflags "-DCSK_SHARED_LIBRARY")
    set(csk_pc_libs_private "")
  else()
    set(csk_pc_cflags "")
    set(csk_pc_libs_private "Libs.private: -lstdc++ -lm -lpthread")
  endif()
  configure_file(cmake/cloudsky.pc.in ${PROJECT_BINARY_DIR}/cloudsky.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/cloudsky.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
    COMPONENT Development)
endif()
