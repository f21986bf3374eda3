# The sample host and the host-side helpers it shares with the tests and the benchmark
# (headless Vulkan device, render session, camera conventions). Not part of cloudsky's API.
find_package(OpenEXR REQUIRED)
find_package(nlohmann_json REQUIRED)

add_library(csk_host STATIC
  host/headless_vulkan.cpp
  host/cloud_session.cpp
  host/camera.cpp)
target_include_directories(csk_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(csk_host PUBLIC cloudsky Vulkan::Vulkan PRIVATE csk_warnings)

# The sample's scene: glTF loading (tinygltf), the embedded default scene, and its raster
# renderer, whose two shaders are compiled to SPIR-V headers here.
find_package(TinyGLTF REQUIRED)
find_package(glm REQUIRED)
find_program(CSK_SAMPLE_GLSLANG glslangValidator REQUIRED)
set(scene_spirv_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${scene_spirv_dir})
set(scene_spirv_headers "")
foreach(stage vert frag)
  string(TOUPPER ${stage} upper)
  set(header ${scene_spirv_dir}/scene_${stage}.h)
  add_custom_command(OUTPUT ${header}
    COMMAND ${CSK_SAMPLE_GLSLANG} -V --target-env vulkan1.1 --vn kScene${stage}_spv
            -I${PROJECT_SOURCE_DIR}/libcloudsky/include -o ${header}
            ${CMAKE_CURRENT_SOURCE_DIR}/shaders/scene.${stage}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/scene.${stage}
            ${PROJECT_SOURCE_DIR}/libcloudsky/include/cloudsky/cloudsky_shadow.glsl
    COMMENT "SPIR-V sample scene.${stage}" VERBATIM)
  list(APPEND scene_spirv_headers ${header})
endforeach()
file(WRITE ${scene_spirv_dir}/scene_spirv.h.in
  "#pragma once\n#include <cstdint>\n#include \"scene_vert.h\"\n#include \"scene_frag.h\"\n"
  "#define kSceneVert kScenevert_spv\n#define kSceneFrag kScenefrag_spv\n")
configure_file(${scene_spirv_dir}/scene_spirv.h.in ${scene_spirv_dir}/scene_spirv.h COPYONLY)
# The window's tone map (window/tone_map.h), compute.
set(tone_map_header ${scene_spirv_dir}/tone_map_comp.h)
add_custom_command(OUTPUT ${tone_map_header}
  COMMAND ${CSK_SAMPLE_GLSLANG} -V --target-env vulkan1.1 --vn kToneMapComp_spv -o ${tone_map_header}
          ${CMAKE_CURRENT_SOURCE_DIR}/shaders/tone_map.comp
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/tone_map.comp
  COMMENT "SPIR-V sample tone_map.comp" VERBATIM)
add_custom_target(csk_scene_spirv DEPENDS ${scene_spirv_headers} ${tone_map_header})
add_library(csk_tone_map STATIC window/tone_map.cpp)
target_include_directories(csk_tone_map PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${scene_spirv_dir})
target_link_libraries(csk_tone_map PUBLIC csk_host PRIVATE csk_warnings)
add_dependencies(csk_tone_map csk_scene_spirv)

# The glTF loader's decoders of compressed content: EXT_meshopt_compression (Debian
# libmeshoptimizer-dev), KHR_draco_mesh_compression (libdraco-dev) and EXT_texture_webp
# (libwebp-dev); scripts/install-deps.sh installs all three.
find_package(meshoptimizer CONFIG QUIET)
if(NOT meshoptimizer_FOUND)
  message(FATAL_ERROR "meshoptimizer not found: cloudsky-sim's glTF loader decodes EXT_meshopt_compression "
                      "with it. Install Debian's libmeshoptimizer-dev (scripts/install-deps.sh does).")
endif()
find_package(draco CONFIG QUIET)
if(NOT draco_FOUND OR NOT TARGET draco::draco)
  message(FATAL_ERROR "Draco not found: cloudsky-sim's glTF loader decodes KHR_draco_mesh_compression "
                      "with it. Install Debian's libdraco-dev (scripts/install-deps.sh does).")
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(WEBP QUIET IMPORTED_TARGET libwebp)
if(NOT WEBP_FOUND)
  message(FATAL_ERROR "libwebp not found (pkg-config libwebp): cloudsky-sim's glTF loader decodes "
                      "EXT_texture_webp images with it. Install Debian's libwebp-dev (scripts/install-deps.sh does).")
endif()
add_library(csk_scene STATIC scene/gltf_loader.cpp scene/gltf_compressed.cpp scene/default_scene.cpp
            scene/scene_renderer.cpp)
target_include_directories(csk_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${scene_spirv_dir})
target_link_libraries(csk_scene PUBLIC csk_host PRIVATE TinyGLTF::TinyGLTF glm::glm nlohmann_json::nlohmann_json
                      meshoptimizer::meshoptimizer draco::draco PkgConfig::WEBP csk_warnings)
add_dependencies(csk_scene csk_scene_spirv)

# Command line and image output, shared with the tests (which exercise the CLI contract).
add_library(csk_sim_core STATIC cli.cpp image_io.cpp weather_io.cpp flight/flight.cpp flight/flight_model.cpp)
target_include_directories(csk_sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(csk_sim_core PUBLIC csk_host PRIVATE OpenEXR::OpenEXR nlohmann_json::nlohmann_json csk_warnings)

if(CSK_BUILD_SAMPLE)
  find_package(glfw3 REQUIRED)
  add_executable(cloudsky-sim main.cpp window/window.cpp window/panel.cpp)
  target_link_libraries(cloudsky-sim PRIVATE csk_sim_core csk_scene csk_tone_map glfw nlohmann_json::nlohmann_json
                        csk_warnings)
  # The tuning panel: Dear ImGui (Debian libimgui-dev: the library, and its GLFW and Vulkan
  # backends as sources under its documentation, compiled here without our warnings).
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  set(imgui_backends /usr/share/doc/libimgui-dev/examples/backends)
  add_library(csk_imgui_backends STATIC ${imgui_backends}/imgui_impl_glfw.cpp ${imgui_backends}/imgui_impl_vulkan.cpp)
  target_include_directories(csk_imgui_backends PUBLIC /usr/include/imgui/backends)
  target_link_libraries(csk_imgui_backends PUBLIC PkgConfig::IMGUI glfw Vulkan::Vulkan)
  target_link_libraries(cloudsky-sim PRIVATE csk_imgui_backends)
endif()
