# mocap-bench-filters: time per update of each filter, side by side, over a precomputed simulated trace.
find_package(benchmark REQUIRED)

add_executable(mocap-bench-filters bench_filters.cpp)
target_link_libraries(mocap-bench-filters PRIVATE mocap::filters mocap::clients_common benchmark::benchmark_main
                                                  mocap::warnings)
