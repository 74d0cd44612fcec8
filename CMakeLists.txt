cmake_minimum_required(VERSION 3.22)
project(trimo VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(TRIMO_WERROR "Treat compiler warnings as errors" ON)
option(TRIMO_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TRIMO_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(TRIMO_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(TRIMO_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

find_program(TRIMO_CCACHE ccache)
if(TRIMO_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${TRIMO_CCACHE})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Ceres REQUIRED)
find_package(Threads REQUIRED)

if(TRIMO_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
endif()
if(TRIMO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Where the project's data files live; the executable and tests look here
# unless TRIMO_DATA_DIR is set in the environment.
set(TRIMO_DATA_DIR "${PROJECT_SOURCE_DIR}/data" CACHE PATH "trimo data directory")

# Eigen checks for heap allocation where a test forbids it (the fused
# real-time path must not allocate); one setting for every target keeps
# Eigen's inline functions identical everywhere.
add_compile_definitions(EIGEN_RUNTIME_NO_MALLOC)

include(cmake/trimo_helpers.cmake)

add_subdirectory(src/trimo)
add_subdirectory(eval)
if(TRIMO_BUILD_BENCHMARKS)
  add_subdirectory(benchmark)
endif()
