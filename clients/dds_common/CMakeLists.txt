find_package(CLI11 REQUIRED)

# Shared by the DDS clients: the DDS options, --speed, the IMU publisher (mocap/imu or mocap/imu_batch), the
# exit-code mapping (and, through mocap::program, the command-line and signal conventions).
add_library(mocap_clients_dds STATIC
  src/dds_client.cpp src/imu_publisher.cpp)
add_library(mocap::clients_dds ALIAS mocap_clients_dds)
target_include_directories(mocap_clients_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mocap_clients_dds PUBLIC mocap::dds mocap::server_core mocap::wire mocap::text mocap::filters
                      mocap::program CLI11::CLI11
                      PRIVATE mocap::warnings)
