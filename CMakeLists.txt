cmake_minimum_required(VERSION 3.20)
project(eigentrack VERSION 0.1.0 LANGUAGES CXX)

# The core is embedded-style C++17: no exceptions, no RTTI, errors by value.
# Host tools and tests may use the full language; they link the same core.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(EIGENTRACK_BUILD_TESTS "Build the unit tests" ON)
option(EIGENTRACK_BUILD_TOOLS "Build the host tools" ON)
option(EIGENTRACK_BUILD_BENCHMARKS "Build the benchmarks (Google Benchmark)" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_compile_options(-Wall -Wextra -Wpedantic)

add_subdirectory(core)
add_subdirectory(hal)
add_subdirectory(firmware)
if(EIGENTRACK_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(EIGENTRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
