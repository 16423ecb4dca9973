cmake_minimum_required(VERSION 3.22)
project(opspace VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OPSPACE_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(OPSPACE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(OPSPACE_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)

# Platform note P1: Debian's Simbody is built without NDEBUG and some of its classes change
# layout with it. Strip -DNDEBUG from every optimized configuration; EIGEN_NO_DEBUG drops
# Eigen's own asserts instead (see cmake/OpspaceCompilerFlags.cmake).
include(cmake/OpspaceCompilerFlags.cmake)
include(cmake/OpspaceDependencies.cmake)

add_subdirectory(toolkit)
add_subdirectory(systems)
add_subdirectory(analysis)
add_subdirectory(studies)

if(OPSPACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
