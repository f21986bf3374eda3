# cloudsky-bench: the Vulkan loader, the C/C++ runtime and OpenEXR (the sample's one image
# module, sample_sim/image_io; scripts/package-device.sh carries its libraries to the GPU
# machine beside cloudsky-sim's). JSON is header-only.
find_package(nlohmann_json REQUIRED)
add_executable(cloudsky-bench main.cpp scenarios.cpp metrics.cpp weather_costs.cpp)
target_include_directories(cloudsky-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cloudsky-bench PRIVATE csk_host csk_sim_core nlohmann_json::nlohmann_json csk_warnings)

# The truth's sky for Mitsuba (bench/truth/truth.py): the library's CPU sky formulas.
add_executable(cloudsky-sky-environment truth/sky_environment.cpp)
target_link_libraries(cloudsky-sky-environment PRIVATE cloudsky_model_cpu csk_warnings)
