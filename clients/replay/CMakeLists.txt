find_package(spdlog REQUIRED)
add_executable(mocap-replay main.cpp latency_probe.cpp)
target_link_libraries(mocap-replay PRIVATE mocap::clients_dds mocap::clients_common spdlog::spdlog mocap::warnings)
# The raw Fast DDS round trip that mocap-replay --latency --baseline-domain compares mocapd with.
add_executable(mocap-relay relay.cpp)
target_link_libraries(mocap-relay PRIVATE mocap::clients_dds mocap::warnings)
