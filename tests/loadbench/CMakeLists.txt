# mocap-bench and the hot path's heap use (docs/performance.md).
find_package(nlohmann_json 3 REQUIRED)
# The two heap-use tests replace malloc (counting_malloc.hpp), which AddressSanitizer owns in a sanitizer
# build (scripts/sanitize.sh), so they are built only without one.
if(NOT MOCAP_SANITIZE)
  # No DDS: ingest checks, FilterBank::push and the SegmentState conversion must not allocate per sample.
  mocap_add_test(mocap_hot_path_alloc_tests server
    SOURCES hot_path_alloc_test.cpp
    LIBS mocap::server_dds mocap_loadbench)
  target_include_directories(mocap_hot_path_alloc_tests PRIVATE ${MOCAP_SERVER_PRIVATE_INCLUDE})
  # DDS (kHotPathAllocDomains): write/take of ImuSample and SegmentState, in process.
  mocap_add_test(mocap_dds_hot_path_alloc_tests dds
    SOURCES dds_hot_path_alloc_test.cpp
    LIBS mocap::dds mocap::idl)
endif()
# mocap-bench as a process against mocap-relay and mocapd (kBenchDomains; with --security, the test PKI of
# tests/security).
mocap_add_test(mocap_bench_tests dds
  SOURCES mocap_bench_smoke_test.cpp
  LIBS nlohmann_json::nlohmann_json)
target_include_directories(mocap_bench_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/server/support)
target_compile_definitions(mocap_bench_tests PRIVATE MOCAP_BENCH_EXE="$<TARGET_FILE:mocap-bench>"
                                                     MOCAPD_EXE="$<TARGET_FILE:mocapd>"
                                                     MOCAP_TEST_PKI_DIR="${MOCAP_TEST_PKI_DIR}")
target_compile_features(mocap_bench_tests PRIVATE cxx_std_20)
add_dependencies(mocap_bench_tests mocap-bench mocapd mocap_test_pki)
# mocap-bench-zero-copy's two processes at a trivial load (kZeroCopyDomains).
mocap_add_test(mocap_zero_copy_smoke_tests dds
  SOURCES zero_copy_smoke_test.cpp
  LIBS nlohmann_json::nlohmann_json)
target_include_directories(mocap_zero_copy_smoke_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/server/support)
target_compile_definitions(mocap_zero_copy_smoke_tests PRIVATE
                           MOCAP_BENCH_ZERO_COPY_EXE="$<TARGET_FILE:mocap-bench-zero-copy>")
target_compile_features(mocap_zero_copy_smoke_tests PRIVATE cxx_std_20)
add_dependencies(mocap_zero_copy_smoke_tests mocap-bench-zero-copy)
