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

# Command line and image output, shared with the tests (which exercise the CLI contract).
add_library(csk_sim_core STATIC cli.cpp image_io.cpp)
target_include_directories(csk_sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(csk_sim_core PUBLIC csk_host PRIVATE OpenEXR::OpenEXR csk_warnings)

if(CSK_BUILD_SAMPLE)
  add_executable(cloudsky-sim main.cpp)
  target_link_libraries(cloudsky-sim PRIVATE csk_sim_core nlohmann_json::nlohmann_json csk_warnings)
endif()
