cmake_minimum_required(VERSION 3.25)
project(strider VERSION 0.1.0 DESCRIPTION "Networked humanoid motion server" LANGUAGES CXX)

option(STRIDER_BUILD_TESTS "Build the Catch2 tests" ON)
option(STRIDER_BUILD_BENCH "Build the benchmarks (needs Orocos KDL)" OFF)
option(STRIDER_FUZZ "Build the fuzz targets as libFuzzer binaries (clang only; see fuzz/run)" OFF)
include(cmake/Sanitizers.cmake)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# Warnings as a target that every project target links, not as global flags.
add_library(strider_warnings INTERFACE)
target_compile_options(strider_warnings INTERFACE -Wall -Wextra -Wpedantic)
# The sanitizers of STRIDER_SANITIZE (none by default) come with the warnings, to every target.
target_link_libraries(strider_warnings INTERFACE strider::sanitizers)
add_library(strider::warnings ALIAS strider_warnings)

# A fuzzer is guided by the coverage of the code it calls, so every library is instrumented: the one
# place where flags are global. nlohmann-json's own code is left out (fuzz/coverage-ignorelist.txt):
# its comparisons cost a campaign a third of its time and guide it through JSON's syntax, not ours.
# Without AddressSanitizer (STRIDER_FUZZ_SANITIZERS=undefined) a target runs several times faster,
# for long campaigns; the corpus they grow is replayed under it.
set(STRIDER_FUZZ_SANITIZERS "address,undefined" CACHE STRING "The sanitizers of the fuzz build: address,undefined or undefined")
if(STRIDER_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,${STRIDER_FUZZ_SANITIZERS} -fno-sanitize-recover=undefined
                      -fsanitize-coverage-ignorelist=${PROJECT_SOURCE_DIR}/fuzz/coverage-ignorelist.txt)
  add_link_options(-fsanitize=${STRIDER_FUZZ_SANITIZERS})
endif()

find_package(glm REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

add_subdirectory(motion)
add_subdirectory(report)
add_subdirectory(documents)
add_subdirectory(protocol)
add_subdirectory(server)
add_subdirectory(cli)
add_subdirectory(client)
add_subdirectory(client-examples)
add_subdirectory(load)

if(STRIDER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(fuzz)
if(STRIDER_BUILD_BENCH)
  add_subdirectory(bench)
endif()
