# mocap::program: what every mocap program shares, mocapd and the clients alike (no DDS): the exit-code
# table, --version and --help conventions, and the stop-signal handling.
find_package(CLI11 REQUIRED)
find_package(fastrtps QUIET)

if(MOCAP_BUILD_SERVER AND fastrtps_VERSION)
  set(fastdds_text "Fast DDS ${fastrtps_VERSION}")
else()
  set(fastdds_text "without Fast DDS")
endif()
# Regenerated on every build, rewritten only when `git describe` changes (so nothing relinks otherwise).
set(version_header ${CMAKE_CURRENT_BINARY_DIR}/generated/version_info.hpp)
add_custom_target(mocap_version_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DTEMPLATE=${CMAKE_CURRENT_SOURCE_DIR}/src/version_info.hpp.in
          -DOUTPUT=${version_header} -DMOCAP_VERSION=${PROJECT_VERSION} "-DMOCAP_FASTDDS_TEXT=${fastdds_text}"
          "-DMOCAP_GIT_DESCRIBE=${MOCAP_GIT_DESCRIBE}" -P ${PROJECT_SOURCE_DIR}/cmake/MocapVersionInfo.cmake
  BYPRODUCTS ${version_header}
  COMMENT "version: git describe"
  VERBATIM)

add_library(mocap_program STATIC src/command_line.cpp src/stop_signals.cpp)
add_library(mocap::program ALIAS mocap_program)
add_dependencies(mocap_program mocap_version_info)
target_include_directories(mocap_program PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(mocap_program PUBLIC CLI11::CLI11 PRIVATE mocap::warnings)
target_compile_features(mocap_program PUBLIC cxx_std_20)
