# libcloudsky: the library. Public headers are C (include/cloudsky/); the implementation
# is C++17 and uses GLM internally. Vulkan is reached only through the host's
# vkGet*ProcAddr: the library links no Vulkan loader.
#
# `cloudsky` is a shared library by default (CSK_SHARED=OFF: static). Shared, it exports
# the csk_* C functions only and carries its C++ runtime as its own dependency, so a C host
# links just -lcloudsky. Static, a host that links with a C driver must add the C++
# runtime: -lstdc++ -lm (and -lpthread before glibc 2.34); the cloudsky target (built or
# installed) carries them, and cloudsky.pc names them in Libs.private.
find_package(glm REQUIRED)
include(GNUInstallDirs)

set(csk_library_sources
  src/api/api.cpp
  src/api/presets.cpp
  src/api/settings.cpp
  src/core/host_memory.cpp
  src/core/log.cpp
  src/vk/vk_device.cpp
  src/vk/vk_functions.cpp
  src/vk/vk_pipeline.cpp
  src/vk/timeline.cpp
  src/passes/pass.cpp
  src/passes/noise_pass.cpp
  src/passes/weather_pass.cpp
  src/passes/cloud_pass.cpp
  src/passes/temporal_pass.cpp
  src/passes/atmosphere_pass.cpp
  src/passes/shadow_pass.cpp
  src/model/atmosphere.cpp
  src/context.cpp
  src/host_images.cpp
  src/frame_setup.cpp
  src/render.cpp
  src/reference/reference_renderer.cpp
  src/weather/metar.cpp
)

# The objects, compiled once for both the library and the white-box test library below.
add_library(cloudsky_objects OBJECT ${csk_library_sources})
target_include_directories(cloudsky_objects
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(cloudsky_objects PUBLIC Vulkan::Headers PRIVATE glm::glm cloudsky_shader_headers csk_warnings)
target_compile_definitions(cloudsky_objects PRIVATE VK_NO_PROTOTYPES CSK_BUILDING_LIBRARY PUBLIC CSK_SHARED_LIBRARY)
set_target_properties(cloudsky_objects PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

if(CSK_SHARED)
  add_library(cloudsky SHARED $<TARGET_OBJECTS:cloudsky_objects>)
  # Before 1.0 a minor version may change struct layouts (cloudsky.h), so the SONAME carries
  # major.minor: a 0.2 host never loads a 0.3 library by accident.
  if(PROJECT_VERSION_MAJOR EQUAL 0)
    set(cloudsky_soversion "${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}")
  else()
    set(cloudsky_soversion "${PROJECT_VERSION_MAJOR}")
  endif()
  set_target_properties(cloudsky PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${cloudsky_soversion})
  # Only csk_* leaves the library; nothing of the C++ runtime is asked of the host.
  target_link_options(cloudsky PRIVATE -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map
                      -Wl,--exclude-libs,ALL)
  # Every symbol resolved at link time, except in the fuzz build, whose instrumented objects
  # call into the sanitizer and libFuzzer runtimes that only the fuzzer executables link.
  if(NOT CSK_FUZZ)
    target_link_options(cloudsky PRIVATE -Wl,--no-undefined)
  endif()
  set_target_properties(cloudsky PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/exports.map)
  target_compile_definitions(cloudsky INTERFACE CSK_SHARED_LIBRARY)
else()
  add_library(cloudsky STATIC $<TARGET_OBJECTS:cloudsky_objects>)
endif()
add_library(cloudsky::cloudsky ALIAS cloudsky)
target_include_directories(cloudsky
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cloudsky PUBLIC Vulkan::Headers PRIVATE Threads::Threads)
if(NOT CSK_SHARED)
  target_link_libraries(cloudsky INTERFACE Threads::Threads)
  # A host target linked by the C driver (a C project, or one whose CXX is enabled only in
  # our directory, as under add_subdirectory) gets the C++ runtime: what the C++ driver
  # links beyond the C driver's own (libstdc++ and libm with GCC). Linked by the C++
  # driver, it gets nothing more.
  set(csk_cxx_runtime ${CMAKE_CXX_IMPLICIT_LINK_LIBRARIES})
  list(REMOVE_ITEM csk_cxx_runtime ${CMAKE_C_IMPLICIT_LINK_LIBRARIES})
  list(REMOVE_DUPLICATES csk_cxx_runtime)
  if(csk_cxx_runtime)
    target_link_libraries(cloudsky INTERFACE "$<$<LINK_LANGUAGE:C>:${csk_cxx_runtime}>")
  endif()
endif()

# Installed: the library and the public headers, nothing else (the export set and the
# package files are in the top-level CMakeLists.txt). The installed target's usage
# requirements are those above: the include folder, CSK_SHARED_LIBRARY when shared,
# Vulkan::Headers, and Threads and the C++ runtime when static. The build-only targets
# (csk_warnings, glm, cloudsky_shader_headers) reach only cloudsky_objects, so nothing of
# them is exported.
if(CSK_INSTALL)
  install(TARGETS cloudsky EXPORT cloudskyTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Runtime NAMELINK_COMPONENT Development
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Development
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT Runtime)
  install(DIRECTORY include/cloudsky DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT Development
    FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp" PATTERN "*.glsl")
endif()

# White-box tests (unit tests of internal functions, fuzz_frame) link the same objects
# statically, with the internal headers on their include path: the shared library
# exports nothing but the C API.
add_library(cloudsky_internal STATIC $<TARGET_OBJECTS:cloudsky_objects>)
target_include_directories(cloudsky_internal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(cloudsky_internal PUBLIC Vulkan::Headers Threads::Threads glm::glm cloudsky_shader_headers)

# The CPU-side model (shared GLSL/C++ formulas) for the reference renderer and tests.
add_library(cloudsky_model INTERFACE)
target_include_directories(cloudsky_model INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(cloudsky_model INTERFACE glm::glm cloudsky_shader_headers)
# Its compiled part (the sky's CPU tables), for tests that link the shared library, whose
# internals are hidden: a copy of the same source, no C API symbols.
add_library(cloudsky_model_cpu STATIC src/model/atmosphere.cpp)
target_link_libraries(cloudsky_model_cpu PUBLIC cloudsky_model PRIVATE csk_warnings)
set_target_properties(cloudsky_model_cpu PROPERTIES POSITION_INDEPENDENT_CODE ON)
