find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(utf8cpp REQUIRED)
find_package(OpenSSL REQUIRED)

# Health, CalibrationPhase and Calibration as plain types: what mocap::wire carries, without the filter bank.
add_library(mocap_server_states STATIC src/states.cpp)
add_library(mocap::server_states ALIAS mocap_server_states)
target_include_directories(mocap_server_states PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mocap_server_states PUBLIC mocap::filters PRIVATE mocap::warnings)
target_compile_features(mocap_server_states PUBLIC cxx_std_20)

# Config, ingest checks, filter bank, skeleton, calibration and the daemon's roles that need no DDS (worker
# threads, commands, calibration life cycle): no DDS include, so it is tested without DDS.
add_library(mocap_server_core STATIC
  src/calibration_coordinator.cpp
  src/calibration_file.cpp
  src/command_handler.cpp
  src/config.cpp
  src/config_actors.cpp
  src/config/bounded_file.cpp
  src/config/config_keys.cpp
  src/config/scalar_text.cpp
  src/config/yaml_reader.cpp
  src/config_print.cpp
  src/config_reload.cpp
  src/daemon_announcement.cpp
  src/filter_bank.cpp
  src/ingest.cpp
  src/orientation_history.cpp
  src/pose_calibration.cpp
  src/ros2_names.cpp
  src/security_files.cpp
  src/skeleton_model.cpp
  src/root_tracker.cpp
  src/unknown_sensors.cpp
  src/worker_pool.cpp)
add_library(mocap::server_core ALIAS mocap_server_core)
target_include_directories(mocap_server_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# yaml-cpp is private: only the loaders (src/config/yaml_reader.hpp) read YAML::Node.
target_link_libraries(mocap_server_core PUBLIC mocap::filters mocap::server_states mocap::dds_spec mocap::text
                      Threads::Threads PRIVATE yaml-cpp spdlog::spdlog utf8cpp OpenSSL::Crypto mocap::warnings)
target_compile_features(mocap_server_core PUBLIC cxx_std_20)

# The DDS side: participant, readers, writers, conversions, the Daemon; src/ stays private to mocapd (and
# white-box tests).
add_library(mocap_server_dds STATIC
  src/dds/actor_pipeline.cpp
  src/dds/batch_filter.cpp
  src/dds/calibration_channel.cpp
  src/dds/command_request.cpp
  src/dds/conversions.cpp
  src/dds/daemon.cpp
  src/dds/imu_inputs.cpp
  src/dds/ros2_input.cpp
  src/dds/segment_data_writers.cpp
  src/dds/sensor_filter.cpp
  src/dds/status_report.cpp)
add_library(mocap::server_dds ALIAS mocap_server_dds)
target_include_directories(mocap_server_dds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mocap_server_dds PUBLIC mocap::server_core mocap::dds mocap::wire spdlog::spdlog Threads::Threads
                      PRIVATE mocap::warnings)
set(MOCAP_SERVER_PRIVATE_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/src CACHE INTERNAL "mocapd's private headers, for white-box tests")

# libsystemd for sd_notify (READY, WATCHDOG, STOPPING under systemd's Type=notify; a no-op elsewhere).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

mocap_add_program(mocapd src/main.cpp src/service_notify.cpp)
target_include_directories(mocapd PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mocapd PRIVATE mocap::server_dds mocap::program spdlog::spdlog PkgConfig::LIBSYSTEMD
                      mocap::warnings)
