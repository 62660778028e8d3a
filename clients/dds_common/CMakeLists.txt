find_package(CLI11 REQUIRED)

# Shared by mocap-replay, mocap-record and mocap-echo: options, wire conversions, stop signals.
add_library(mocap_clients_dds STATIC
  src/dds_client.cpp)
add_library(mocap::clients_dds ALIAS mocap_clients_dds)
target_include_directories(mocap_clients_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mocap_clients_dds PUBLIC mocap::dds mocap::server_core mocap::filters CLI11::CLI11
                      mocap::server_dds
                      PRIVATE mocap::warnings)
