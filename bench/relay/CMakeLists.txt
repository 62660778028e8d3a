# The raw Fast DDS round trip that mocap-replay --latency --baseline-domain compares mocapd with.
mocap_add_tool(mocap-relay relay.cpp)
target_link_libraries(mocap-relay PRIVATE mocap::clients_dds mocap::warnings)
