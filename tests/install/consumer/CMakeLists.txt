# An outside C project that uses the installed cloudsky, as a host engine would:
# find_package(cloudsky) and nothing of cloudsky's source or build tree.
# Built by tests/install/install_and_consume.sh with CMAKE_PREFIX_PATH = the install prefix;
# consumer.c is copied in by that script (the tests' minimal C99 host).
cmake_minimum_required(VERSION 3.20)
project(cloudsky_consumer LANGUAGES C)

find_package(cloudsky 0.5 REQUIRED)
find_package(Vulkan REQUIRED) # the loader, for the consumer's own Vulkan calls
message(STATUS "cloudsky ${cloudsky_VERSION} from ${cloudsky_DIR}")

add_executable(consumer consumer.c)
set_target_properties(consumer PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(consumer PRIVATE -Wall -Wextra -Werror -pedantic)
target_link_libraries(consumer PRIVATE cloudsky::cloudsky Vulkan::Vulkan m)
