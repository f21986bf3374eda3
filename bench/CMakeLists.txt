# cloudsky-bench: depends on the Vulkan loader and the C/C++ runtime only (the EXR writer
# is its own, JSON is header-only), so the binary runs on a bare GPU machine.
find_package(nlohmann_json REQUIRED)
add_executable(cloudsky-bench main.cpp scenarios.cpp metrics.cpp exr_writer.cpp)
target_include_directories(cloudsky-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cloudsky-bench PRIVATE csk_host nlohmann_json::nlohmann_json csk_warnings)
