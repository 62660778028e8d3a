# The DDS domains of the tests: every family of tests that starts participants gets a range of its own, one
# domain per test index, handed out one after the other from 1 (0 is what users run on), so no two ranges meet.
# Why it matters: ctest runs tests side by side, and a test that checks /dev/shm for the Fast DDS port files
# its processes left behind can only tell its own files from another's by the domain in their names (a live
# process of another test in the same domain holds port files it need not have open at that instant).
# One table for every language: C++ tests include the generated mocap_test_domains.hpp, the node and shell
# tests get MOCAP_TEST_DOMAIN from ctest. Fast DDS allows domains 0..232 (the port 7400 + 250 × domain + offset
# must fit in 16 bits). Two test runs on one machine at once share the table, and may meet; the measurements
# that docs/performance.md and docs/daemon.md run by hand use domains above the table's. A second run on the
# same machine (a second work tree) stays apart with -DMOCAP_TEST_DOMAIN_FIRST=100.
#
#   name (C++ constant)        tests                                                        count
set(MOCAP_TEST_DOMAIN_TABLE
  kDdsDomains               13  # tests/dds: 0 loopback, 1..6 and 11 pipeline, 7 and 12 partitions, 8 crashed ports, 9 reload, 10 calibration
  kCalibrationTopicDomains   3  # tests/dds/calibration_topic_test.cpp's in-process tests
  kSimChainDomains           2  # tests/clients/sim_chain_test.cpp: 0 in batches, 1 per sample
  kWalkChainDomains          1  # tests/clients/walk_chain_test.cpp
  kTwoActorsDomains          2  # tests/clients/two_actors_test.cpp: 0 calibration and commands, 1 workers
  kSkeletonProofDomains      1  # tests/clients/skeleton_proof_test.cpp
  kRecordDomains             5  # tests/record, Rig(index)
  kReliabilityDomains       28  # tests/reliability: 0..7 fault table, 10..13 processes, 20..23 payloads, 25..27 soak, Cyclone
  kRos2Domains               3  # tests/ros2
  kOneHostDomains            2  # tests/deploy/multihost_test.cpp's reference chains on this machine
  kLabDomains                2  # multi-host (0) and hot standby (1), inside network namespaces of their own
  kServiceDomains            1  # tests/deploy/service_test.cpp
  kContainerDomains          2  # tests/deploy/container_test.sh: 0 prebuilt, 1 from source
  kSecurityDomains           4  # tests/security
  kBenchDomains              5  # tests/loadbench mocap-bench: 0-1 per sample, 2-3 batched, 4 security
  kHotPathAllocDomains       2  # tests/loadbench/dds_hot_path_alloc_test.cpp
  kWebDomains                7  # tests/web, in the order of tests/web/CMakeLists.txt
  kZeroCopyDomains           2  # tests/loadbench/zero_copy_smoke_test.cpp
  kBlenderDomains            1  # tests/record/blender_take_test.py
  kVmcDomains                2  # tests/vmc
  kRawTakeDomains            2  # tests/record/raw_take_test.cpp: 0 every sample bit for bit, 1 kill -9
)

# mocap_test_domain(OUT NAME INDEX): the domain of test INDEX of family NAME (for tests that are not C++).
set(MOCAP_TEST_DOMAIN_FIRST 1 CACHE STRING "The first DDS domain of the test domain table")

function(mocap_test_domain out name index)
  set(first ${MOCAP_TEST_DOMAIN_FIRST})
  set(table ${MOCAP_TEST_DOMAIN_TABLE})
  while(table)
    list(POP_FRONT table family count)
    if(family STREQUAL name)
      if(index GREATER_EQUAL count)
        message(FATAL_ERROR "${name} has ${count} test domains, not an index ${index}")
      endif()
      math(EXPR domain "${first} + ${index}")
      set(${out} ${domain} PARENT_SCOPE)
      return()
    endif()
    math(EXPR first "${first} + ${count}")
  endwhile()
  message(FATAL_ERROR "no test domain family ${name} in tests/test_domains.cmake")
endfunction()

# The header for the C++ tests: one DomainRange per family.
set(first ${MOCAP_TEST_DOMAIN_FIRST})
set(table ${MOCAP_TEST_DOMAIN_TABLE})
set(ranges "")
while(table)
  list(POP_FRONT table family count)
  string(APPEND ranges "inline constexpr DomainRange ${family}{${first}, ${count}, \"${family}\"};\n")
  math(EXPR first "${first} + ${count}")
endwhile()
math(EXPR last "${first} - 1")
if(last GREATER 232)
  message(FATAL_ERROR "tests/test_domains.cmake hands out domains up to ${last}; Fast DDS allows 0..232")
endif()
set(MOCAP_TEST_DOMAINS_INCLUDE_DIR ${CMAKE_BINARY_DIR}/tests/generated)
file(CONFIGURE OUTPUT ${MOCAP_TEST_DOMAINS_INCLUDE_DIR}/mocap_test_domains.hpp CONTENT [[
// Generated from tests/test_domains.cmake, which says why the ranges are disjoint: edit the table there.
#pragma once

#include <stdexcept>
#include <string>

namespace mocap::test {

/// A family's DDS domains: test `index` of it runs on at(index).
struct DomainRange {
  int first;
  int count;
  const char* family;

  int at(int index) const {
    if (index < 0 || index >= count)
      throw std::out_of_range(std::string(family) + " has " + std::to_string(count) + " test domains, not an index " +
                              std::to_string(index));
    return first + index;
  }
};

@ranges@
}  // namespace mocap::test
]] @ONLY)
