find_package(spdlog REQUIRED)
mocap_add_program(mocap-replay main.cpp latency_probe.cpp)
target_link_libraries(mocap-replay PRIVATE mocap::clients_dds mocap::clients_common spdlog::spdlog mocap::warnings)
