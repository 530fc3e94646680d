cmake_minimum_required(VERSION 3.22)
project(largesteps VERSION 0.1.0 LANGUAGES CXX)

# Options are prefixed so that a game embedding largesteps with add_subdirectory keeps its own.
set(LARGESTEPS_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(LARGESTEPS_TOP_LEVEL ON)
endif()
option(LARGESTEPS_BUILD_TESTS "Build the Catch2 test suite" ${LARGESTEPS_TOP_LEVEL})
option(LARGESTEPS_BUILD_TOOLS "Build the largesteps command-line program" ${LARGESTEPS_TOP_LEVEL})

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
if(LARGESTEPS_TOP_LEVEL)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Warnings for our own targets only; third-party headers come in as SYSTEM.
add_library(largesteps_warnings INTERFACE)
target_compile_options(largesteps_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# No fused multiply-add contraction: results must not depend on what the compiler chose to fuse
# (determinism across builds and thread counts, see tests/determinism_test.cpp).
add_library(largesteps_determinism INTERFACE)
target_compile_options(largesteps_determinism INTERFACE -ffp-contract=off)

add_subdirectory(cloth)
add_subdirectory(engine)
add_subdirectory(samples)
if(LARGESTEPS_BUILD_TOOLS)
  add_subdirectory(tools/cli)
endif()
if(LARGESTEPS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
