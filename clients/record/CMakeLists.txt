find_package(spdlog REQUIRED)
mocap_add_program(mocap-record main.cpp)
target_link_libraries(mocap-record PRIVATE mocap::clients_dds mocap::clients_common spdlog::spdlog mocap::warnings)
