find_package(spdlog REQUIRED)
add_executable(mocap-sim main.cpp)
target_link_libraries(mocap-sim PRIVATE mocap::clients_dds mocap::clients_common spdlog::spdlog mocap::warnings)
