find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
# The load generator and probe (also used by tests/loadbench: the generated configuration).
add_library(mocap_loadbench STATIC bench_config.cpp load_pass.cpp process.cpp turning_sample.cpp)
target_include_directories(mocap_loadbench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mocap_loadbench PUBLIC mocap::clients_dds mocap::bench_common PRIVATE yaml-cpp mocap::warnings)
# mocap-bench: starts mocap-relay and mocapd itself, measures both side by side.
mocap_add_tool(mocap-bench main.cpp)
target_link_libraries(mocap-bench PRIVATE mocap_loadbench nlohmann_json::nlohmann_json spdlog::spdlog
                      mocap::warnings)
target_compile_definitions(mocap-bench PRIVATE MOCAPD_EXE="$<TARGET_FILE:mocapd>"
                                               MOCAP_RELAY_EXE="$<TARGET_FILE:mocap-relay>")
add_dependencies(mocap-bench mocapd mocap-relay)
