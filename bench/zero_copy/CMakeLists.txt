find_package(nlohmann_json 3 REQUIRED)
# mocap-bench-zero-copy: mocapd's keyed ImuBatch over SHM against an unkeyed plain batch with data-sharing,
# writer and reader in two processes (docs/performance.md; its figures: docs/results/2026-12-zero-copy.md).
# Its IDL is its own, not a wire type.
mocap_add_idl(mocap_zero_copy_idl ${CMAKE_CURRENT_SOURCE_DIR} PlainImuBatch.idl)
mocap_add_tool(mocap-bench-zero-copy main.cpp plain_batch.cpp reader.cpp rounds.cpp writer.cpp)
target_link_libraries(mocap-bench-zero-copy PRIVATE mocap_loadbench mocap_zero_copy_idl
                      nlohmann_json::nlohmann_json mocap::warnings)
