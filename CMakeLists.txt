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
include(cmake/MocapProgram.cmake)

add_subdirectory(server/program)
add_subdirectory(filters)
if(MOCAP_BUILD_SERVER)
  add_subdirectory(idl)
  add_subdirectory(server)
endif()
add_subdirectory(clients)

# What an installed tree (the container image, a package) needs beside the programs: the example
# configurations, the systemd unit and mocap-web's page (run mocap-web with --root PREFIX/share/mocap/web).
install(FILES config/full_body.yaml config/upper_body.yaml config/single_sensor.yaml config/broad_replay.yaml
        DESTINATION share/mocap/config)
install(FILES config/systemd/mocapd.service DESTINATION lib/systemd/system)
if(TARGET mocap_web_page)
  install(DIRECTORY ${MOCAP_WEB_PAGE_DIR}/ DESTINATION share/mocap/web)
endif()
if(MOCAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
