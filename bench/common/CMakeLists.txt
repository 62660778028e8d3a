# What the lab instruments share: medians and the process's own CPU time, and the synthetic sensor they
# all send.
add_library(mocap_bench_common STATIC src/bench_stats.cpp src/turning_sensor.cpp)
add_library(mocap::bench_common ALIAS mocap_bench_common)
target_include_directories(mocap_bench_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mocap_bench_common PRIVATE mocap::warnings)
target_compile_features(mocap_bench_common PUBLIC cxx_std_20)
