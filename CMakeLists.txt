cmake_minimum_required(VERSION 3.22)
project(mocap VERSION 0.1.0 DESCRIPTION "Inertial motion-capture server over DDS" LANGUAGES CXX)

option(MOCAP_BUILD_SERVER "Build the DDS wire types, mocapd and the DDS clients (needs Fast DDS)" ON)
option(MOCAP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(MOCAP_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(MOCAP_WERROR "Treat warnings as errors" OFF)

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(cmake/MocapWarnings.cmake)

add_subdirectory(filters)
add_subdirectory(clients)
if(MOCAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
