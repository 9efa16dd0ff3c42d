cmake_minimum_required(VERSION 3.25)
project(modalbench
  VERSION 0.1.0
  DESCRIPTION "Benchmarks physics engines on a 2-DOF pendulum-spring-cart with a known answer"
  LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Every binary people run lands in build/bin (or <binary dir>/bin for presets).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(MODALBENCH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MODALBENCH_BUILD_BENCHMARKS "Build the Google Benchmark timing binary" ON)
option(MODALBENCH_WERROR "Treat compiler warnings as errors" OFF)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(ModalbenchWarnings)
include(ModalbenchDependencies)
include(ModalbenchEmbed)
include(NodeDriver)

add_subdirectory(core)
add_subdirectory(scenarios)
add_subdirectory(engines)
add_subdirectory(bench)

if(MODALBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
