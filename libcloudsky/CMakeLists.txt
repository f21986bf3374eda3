# libcloudsky: the library. Public headers are C (include/cloudsky/); the implementation
# is C++17 and uses GLM internally. Vulkan is reached only through the host's
# vkGet*ProcAddr: the library links no Vulkan loader.
find_package(glm REQUIRED)

add_library(cloudsky
  src/api/api.cpp
  src/api/presets.cpp
  src/api/settings.cpp
  src/core/host_memory.cpp
  src/core/log.cpp
  src/vk/vk_device.cpp
  src/vk/vk_functions.cpp
  src/vk/vk_pipeline.cpp
  src/vk/timeline.cpp
  src/passes/noise_pass.cpp
  src/passes/weather_pass.cpp
  src/passes/cloud_pass.cpp
  src/context.cpp
  src/host_images.cpp
  src/frame_setup.cpp
  src/render.cpp
  src/reference/reference_renderer.cpp
)
add_library(cloudsky::cloudsky ALIAS cloudsky)
target_include_directories(cloudsky
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Vulkan headers only (types); no loader.
target_link_libraries(cloudsky PUBLIC Vulkan::Headers Threads::Threads PRIVATE glm::glm cloudsky_shader_headers csk_warnings)
target_compile_definitions(cloudsky PRIVATE VK_NO_PROTOTYPES CSK_BUILDING_LIBRARY)
if(BUILD_SHARED_LIBS)
  target_compile_definitions(cloudsky PUBLIC CSK_SHARED_LIBRARY)
  set_target_properties(cloudsky PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
endif()
set_target_properties(cloudsky PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The CPU-side model (shared GLSL/C++ formulas) for the reference renderer and tests.
add_library(cloudsky_model INTERFACE)
target_include_directories(cloudsky_model INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(cloudsky_model INTERFACE glm::glm cloudsky_shader_headers)
