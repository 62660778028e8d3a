find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Config, ingest checks, filter bank, skeleton and calibration: no DDS include, so it is tested without DDS.
add_library(mocap_server_core STATIC
  src/calibration_file.cpp
  src/config.cpp
  src/config_print.cpp
  src/filter_bank.cpp
  src/ingest.cpp
  src/orientation_history.cpp
  src/pose_calibration.cpp
  src/skeleton_model.cpp
  src/yaml_reader.cpp)
add_library(mocap::server_core ALIAS mocap_server_core)
target_include_directories(mocap_server_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# yaml-cpp is public: mocap/server/yaml_reader.hpp reads YAML::Node.
target_link_libraries(mocap_server_core PUBLIC mocap::filters mocap::dds_spec yaml-cpp PRIVATE mocap::warnings)
target_compile_features(mocap_server_core PUBLIC cxx_std_20)

# The DDS side: participant, readers, writers, conversions, the Daemon.
add_library(mocap_server_dds STATIC
  src/dds/conversions.cpp
  src/dds/daemon.cpp)
add_library(mocap::server_dds ALIAS mocap_server_dds)
target_include_directories(mocap_server_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mocap_server_dds PUBLIC mocap::server_core mocap::dds spdlog::spdlog Threads::Threads
                      PRIVATE mocap::warnings)

add_executable(mocapd src/main.cpp)
target_link_libraries(mocapd PRIVATE mocap::server_dds CLI11::CLI11 spdlog::spdlog mocap::warnings)
target_compile_definitions(mocapd PRIVATE MOCAP_VERSION="${PROJECT_VERSION}")
