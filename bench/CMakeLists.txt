# cloudsky-bench: the Vulkan loader, the C/C++ runtime and OpenEXR (the sample's one image
# module, sample_sim/image_io; scripts/package-device.sh carries its libraries to the GPU
# machine beside cloudsky-sim's). JSON is header-only.
find_package(nlohmann_json REQUIRED)
add_executable(cloudsky-bench main.cpp scenarios.cpp metrics.cpp weather_costs.cpp cost_model.cpp)
target_include_directories(cloudsky-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cloudsky-bench PRIVATE csk_host csk_sim_core nlohmann_json::nlohmann_json csk_warnings)

# The truth's sky for Mitsuba (bench/truth/truth.py): the library's CPU sky formulas.
add_executable(cloudsky-sky-environment truth/sky_environment.cpp)
target_link_libraries(cloudsky-sky-environment PRIVATE cloudsky_model_cpu csk_warnings)

# The density grid as OpenVDB (bench/truth/vol_to_vdb.cpp), for renderers that read .vdb:
# Debian's libopenvdb-dev, whose headers need Boost's (libboost-dev) and which links TBB and
# Imath. Never a dependency of the library; skipped where they are missing. (Debian's
# FindOpenVDB.cmake is not used: it replaces CMake's own OpenEXR/Imath modules for the whole
# project and requires Boost iostreams, which the headers do not need.)
find_package(Imath CONFIG QUIET)
find_path(CSK_OPENVDB_INCLUDE_DIR openvdb/openvdb.h)
find_path(CSK_BOOST_INCLUDE_DIR boost/numeric/conversion/conversion_traits.hpp)
find_library(CSK_OPENVDB_LIBRARY openvdb)
find_library(CSK_TBB_LIBRARY tbb)
if(CSK_OPENVDB_INCLUDE_DIR AND CSK_BOOST_INCLUDE_DIR AND CSK_OPENVDB_LIBRARY AND CSK_TBB_LIBRARY AND TARGET Imath::Imath)
  add_executable(cloudsky-vol-to-vdb truth/vol_to_vdb.cpp)
  target_include_directories(cloudsky-vol-to-vdb SYSTEM PRIVATE ${CSK_OPENVDB_INCLUDE_DIR} ${CSK_BOOST_INCLUDE_DIR})
  target_link_libraries(cloudsky-vol-to-vdb PRIVATE ${CSK_OPENVDB_LIBRARY} ${CSK_TBB_LIBRARY} Imath::Imath)
else()
  message(STATUS "OpenVDB (libopenvdb-dev, libboost-dev) not found: cloudsky-vol-to-vdb is not built")
endif()
