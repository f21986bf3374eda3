# The Python package's native part, built by scikit-build-core (pyproject.toml) from the
# cloudsky checkout two levels up: libcloudsky itself (shared) and the ctypes shim
# (src/pyhost.cpp over the sample host's Vulkan helpers, sample_sim/host/), both installed
# into the package folder `cloudsky/`, the shim with RPATH $ORIGIN.
cmake_minimum_required(VERSION 3.20)
project(cloudsky_python LANGUAGES C CXX)

set(CSK_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../.." CACHE PATH "The cloudsky checkout to build")
if(NOT EXISTS "${CSK_SOURCE_DIR}/libcloudsky/CMakeLists.txt")
  message(FATAL_ERROR "cloudsky's sources are not at ${CSK_SOURCE_DIR}: build the package from the "
                      "checkout (pip install ./bindings/python), or pass -DCSK_SOURCE_DIR=<checkout>")
endif()

# Just the library: no tests, sample, benchmark or install rules of its own (the package
# installs what it ships below). EXCLUDE_FROM_ALL: only what the shim needs is built.
set(CSK_BUILD_TESTS OFF)
set(CSK_BUILD_SAMPLE OFF)
set(CSK_BUILD_BENCH OFF)
set(CSK_INSTALL OFF)
set(CSK_SHARED ON)
set(CSK_WERROR OFF)
find_package(Vulkan REQUIRED) # the shim links the loader; the library does not
add_subdirectory("${CSK_SOURCE_DIR}" cloudsky EXCLUDE_FROM_ALL)

# The shim. The sample host's sources are compiled in directly (the sample's own targets are
# not part of an add_subdirectory() build).
set(csk_host_dir "${CSK_SOURCE_DIR}/sample_sim")
add_library(cloudsky_pyhost SHARED
  src/pyhost.cpp
  ${csk_host_dir}/host/headless_vulkan.cpp
  ${csk_host_dir}/host/cloud_session.cpp
  ${csk_host_dir}/host/camera.cpp)
target_include_directories(cloudsky_pyhost PRIVATE ${csk_host_dir})
target_link_libraries(cloudsky_pyhost PRIVATE cloudsky Vulkan::Vulkan csk_warnings)
# Only pyhost_* leaves the shim.
target_link_options(cloudsky_pyhost PRIVATE -Wl,--no-undefined
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/src/pyhost.map)
set_target_properties(cloudsky_pyhost PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  INSTALL_RPATH "$ORIGIN"
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/pyhost.map)

# Into the package: the shim and the library under its soname (a wheel holds no symlinks).
get_target_property(csk_soversion cloudsky SOVERSION)
install(TARGETS cloudsky_pyhost LIBRARY DESTINATION cloudsky)
install(FILES $<TARGET_FILE:cloudsky> DESTINATION cloudsky RENAME libcloudsky.so.${csk_soversion})
