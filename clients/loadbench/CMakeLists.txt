find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
# The load generator and probe (also used by tests/loadbench: the generated configuration).
add_library(mocap_loadbench STATIC bench_config.cpp load_pass.cpp process.cpp)
target_include_directories(mocap_loadbench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mocap_loadbench PUBLIC mocap::clients_dds PRIVATE yaml-cpp mocap::warnings)
# mocap-bench: starts mocap-relay and mocapd itself, measures both side by side.
mocap_add_program(mocap-bench main.cpp)
target_link_libraries(mocap-bench PRIVATE mocap_loadbench nlohmann_json::nlohmann_json spdlog::spdlog
                      mocap::warnings)
target_compile_definitions(mocap-bench PRIVATE MOCAPD_EXE="$<TARGET_FILE:mocapd>"
                                               MOCAP_RELAY_EXE="$<TARGET_FILE:mocap-relay>")
add_dependencies(mocap-bench mocapd mocap-relay)
# mocap-bench-zero-copy: mocapd's keyed ImuBatch over SHM against an unkeyed plain batch with data-sharing,
# writer and reader in two processes (docs/performance.md; its figures: docs/results/2026-12-zero-copy.md).
# Its IDL is its own, not a wire type.
mocap_add_idl(mocap_zero_copy_idl ${CMAKE_CURRENT_SOURCE_DIR}/zero_copy PlainImuBatch.idl)
mocap_add_program(mocap-bench-zero-copy zero_copy/main.cpp)
target_link_libraries(mocap-bench-zero-copy PRIVATE mocap_loadbench mocap_zero_copy_idl
                      nlohmann_json::nlohmann_json mocap::warnings)
