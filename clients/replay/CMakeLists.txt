find_package(spdlog REQUIRED)
mocap_add_program(mocap-replay main.cpp latency_probe.cpp)
target_link_libraries(mocap-replay PRIVATE mocap::clients_dds mocap::clients_common spdlog::spdlog mocap::warnings)
# The raw Fast DDS round trip that mocap-replay --latency --baseline-domain compares mocapd with.
mocap_add_program(mocap-relay relay.cpp)
target_link_libraries(mocap-relay PRIVATE mocap::clients_dds mocap::warnings)
