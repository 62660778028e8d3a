find_package(GTest REQUIRED)
include(GoogleTest)

# Where tests find committed test data and the BROAD development trials (CI has ../shared beside the repo).
set(MOCAP_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")
set(MOCAP_BROAD_DIR_DEFAULT "${PROJECT_SOURCE_DIR}/../shared/data/broad")

include(test_domains.cmake)

# Under the sanitizers (scripts/sanitize.sh) everything runs several times slower: every test's timeout,
# and the bounds a test puts on the pace of processes (not on a property such as a failover), grow by this.
if(MOCAP_SANITIZE)
  set(MOCAP_SANITIZER_SLOWDOWN 4)
else()
  set(MOCAP_SANITIZER_SLOWDOWN 1)
endif()

# mocap_discover_tests(NAME LABEL [TIMEOUT S] [COST S] [TEST_FILTER PATTERN] [RESOURCE_LOCK NAME]): NAME's
# gtest cases as ctest tests (those PATTERN matches, default all) with LABEL and a TIMEOUT by label (dds 120 s,
# others 60 s) unless TIMEOUT says otherwise, times MOCAP_SANITIZER_SLOWDOWN. COST, about the seconds its
# longest case takes, makes ctest -j start them first, so that a clean tree (no timings from an earlier run)
# does not end on one long test. Tests of one RESOURCE_LOCK never run at the same time: "realtime_chain" is the
# live chains judged against the simulator's truth, which under ASan on two cores lost accuracy beside each
# other (SkeletonProof, TwoActors; docs/reliability.md, "Sanitizers").
function(mocap_discover_tests name label)
  cmake_parse_arguments(ARG "" "TIMEOUT;COST;TEST_FILTER;RESOURCE_LOCK" "" ${ARGN})
  if(ARG_TIMEOUT)
    set(timeout ${ARG_TIMEOUT})
  elseif(label STREQUAL "dds")
    set(timeout 120)
  else()
    set(timeout 60)
  endif()
  math(EXPR timeout "${timeout} * ${MOCAP_SANITIZER_SLOWDOWN}")
  set(properties LABELS ${label} TIMEOUT ${timeout})
  if(ARG_COST)
    list(APPEND properties COST ${ARG_COST})
  endif()
  if(ARG_RESOURCE_LOCK)
    list(APPEND properties RESOURCE_LOCK ${ARG_RESOURCE_LOCK})
  endif()
  set(filter)
  if(ARG_TEST_FILTER)
    set(filter TEST_FILTER ${ARG_TEST_FILTER})
  endif()
  gtest_discover_tests(${name} ${filter} PROPERTIES ${properties} DISCOVERY_TIMEOUT 60)
endfunction()

# mocap_add_test(NAME LABEL SOURCES... LIBS ... [TIMEOUT S] [COST S] [TEST_FILTER PATTERN]): one gtest
# executable, its cases discovered as mocap_discover_tests says (a hung test fails instead of stalling the run;
# multi-process DDS tests get more room).
function(mocap_add_test name label)
  cmake_parse_arguments(ARG "" "TIMEOUT;COST;TEST_FILTER;RESOURCE_LOCK" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main mocap::warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support ${PROJECT_SOURCE_DIR}/tests/support
                             ${MOCAP_TEST_DOMAINS_INCLUDE_DIR})
  target_compile_definitions(${name} PRIVATE
    MOCAP_TEST_DATA_DIR="${MOCAP_TEST_DATA_DIR}"
    MOCAP_BROAD_DIR_DEFAULT="${MOCAP_BROAD_DIR_DEFAULT}")
  set(discovery)
  foreach(key TIMEOUT COST TEST_FILTER RESOURCE_LOCK)
    if(ARG_${key})
      list(APPEND discovery ${key} ${ARG_${key}})
    endif()
  endforeach()
  mocap_discover_tests(${name} ${label} ${discovery})
endfunction()

# Cyclone DDS from Debian (cyclonedds-dev, cyclonedds-tools' idlc): the DDS implementation this project did not
# write, for the interop tests of tests/reliability and tests/ros2. Without it they fail under CI=true and
# skip elsewhere (MOCAP_REQUIRE), like missing data.
find_package(CycloneDDS QUIET)
if(CycloneDDS_FOUND)
  enable_language(C)
else()
  message(STATUS "Cyclone DDS not found: the Cyclone interop tests fail under CI=true (apt-get install cyclonedds-dev cyclonedds-tools)")
endif()

# mocap_add_cyclone_program(NAME OUT_VAR SOURCE IDL_DIR IDL_FILES...): a C program of Cyclone DDS with the
# types idlc makes of the IDL files (final, XCDR1, no type information: what Fast DDS 2.9 speaks). OUT_VAR is
# set to its path for the tests, or to "" without Cyclone DDS.
function(mocap_add_cyclone_program name out_var source idl_dir)
  if(NOT CycloneDDS_FOUND)
    set(${out_var} "" PARENT_SCOPE)
    return()
  endif()
  set(idl_paths)
  foreach(idl ${ARGN})
    list(APPEND idl_paths ${idl_dir}/${idl})
  endforeach()
  idlc_generate(TARGET ${name}_types FILES ${idl_paths} INCLUDES ${idl_dir} DEFAULT_EXTENSIBILITY final NO_TYPE_INFO)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${name}_types CycloneDDS::ddsc mocap::warnings)
  set(${out_var} "$<TARGET_FILE:${name}>" PARENT_SCOPE)
endfunction()

add_subdirectory(filters)
add_subdirectory(clients)
if(MOCAP_BUILD_SERVER)
  add_subdirectory(programs)
  add_subdirectory(server)
  add_subdirectory(dds)
  add_subdirectory(security)
  add_subdirectory(loadbench)
  add_subdirectory(record)
  add_subdirectory(web)
  add_subdirectory(deploy)
  add_subdirectory(reliability)
  add_subdirectory(ros2)
  add_subdirectory(vmc)
endif()

# GCC 12 with -fsanitize=address warns -Wmaybe-uninitialized inside libstdc++'s std::function where
# std::regex uses it (a false positive: the same sources are clean without the sanitizer, and ASan itself
# checks the reads at run time), so in a sanitizer build the sources that use std::regex go without it.
if(MOCAP_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND MOCAP_BUILD_SERVER)
  set_source_files_properties(dds/pipeline_test.cpp TARGET_DIRECTORY mocap_dds_tests
                              PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
  set_source_files_properties(deploy/multihost_test.cpp deploy/service_test.cpp TARGET_DIRECTORY mocap_deploy_tests
                              PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
  set_source_files_properties(reliability/soak_test.cpp TARGET_DIRECTORY mocap_soak_test
                              PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
