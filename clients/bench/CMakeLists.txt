# mocap-bench-filters: time per update of each filter, side by side, over a precomputed simulated trace.
find_package(benchmark REQUIRED)
if(NOT TARGET mocap::test_support)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tests/support ${PROJECT_BINARY_DIR}/tests/support)
endif()

add_executable(mocap-bench-filters bench_filters.cpp)
target_link_libraries(mocap-bench-filters PRIVATE mocap::filters mocap::test_support benchmark::benchmark_main
                                                  mocap::warnings)
