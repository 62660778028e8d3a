find_package(spdlog REQUIRED)
mocap_add_program(mocap-sim main.cpp)
target_link_libraries(mocap-sim PRIVATE mocap::clients_dds mocap::clients_common spdlog::spdlog mocap::warnings)
