mocap_add_test(mocap_server_core_tests server
  SOURCES config_test.cpp config_reload_test.cpp ingest_test.cpp filter_bank_test.cpp skeleton_model_test.cpp
    orientation_history_test.cpp pose_calibration_test.cpp calibration_file_test.cpp skeleton_config_test.cpp
    filter_bank_frame_test.cpp unknown_sensors_test.cpp yaml_reader_test.cpp actors_config_test.cpp
    root_tracker_test.cpp
  LIBS mocap::server_core mocap::clients_common yaml-cpp)
target_include_directories(mocap_server_core_tests PRIVATE ${MOCAP_SERVER_PRIVATE_INCLUDE})
target_compile_definitions(mocap_server_core_tests PRIVATE MOCAP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

# The start-up proof, offline: the simulated actor calibrated 2 s after power-on (FilterBank and
# PoseCalibrator as mocapd drives them, without DDS).
mocap_add_test(mocap_cold_start_calibration_test server SOURCES cold_start_calibration_test.cpp
  LIBS mocap::server_core mocap::clients_common)
target_compile_definitions(mocap_cold_start_calibration_test PRIVATE MOCAP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

# mocapd's command line (--check-config, --help): runs the built executable, creates no DDS entity.
mocap_add_test(mocapd_cli_tests server SOURCES mocapd_cli_test.cpp)
target_compile_definitions(mocapd_cli_tests PRIVATE
  MOCAP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config" MOCAPD_EXE="$<TARGET_FILE:mocapd>")
target_compile_features(mocapd_cli_tests PRIVATE cxx_std_20)
add_dependencies(mocapd_cli_tests mocapd)

# The daemon's roles, each tested without a participant; the wire test links mocapd's DDS library for the
# wire types only. worker_pool_test also runs under ThreadSanitizer (a build with MOCAP_SANITIZE=thread).
mocap_add_test(mocap_worker_pool_test server SOURCES worker_pool_test.cpp LIBS mocap::server_core)
target_include_directories(mocap_worker_pool_test PRIVATE ${MOCAP_SERVER_PRIVATE_INCLUDE})
mocap_add_test(mocap_daemon_roles_test server
  SOURCES calibration_coordinator_test.cpp command_handler_test.cpp daemon_announcement_test.cpp
    publish_cadence_test.cpp
  LIBS mocap::server_core)
target_include_directories(mocap_daemon_roles_test PRIVATE ${MOCAP_SERVER_PRIVATE_INCLUDE})
target_compile_definitions(mocap_daemon_roles_test PRIVATE MOCAP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
mocap_add_test(mocap_daemon_roles_wire_test dds SOURCES actor_pipeline_test.cpp status_report_test.cpp
  LIBS mocap::server_dds)
target_include_directories(mocap_daemon_roles_wire_test PRIVATE ${MOCAP_SERVER_PRIVATE_INCLUDE})
target_compile_definitions(mocap_daemon_roles_wire_test PRIVATE MOCAP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
# config/README.md's key tables against the loader's key table (server/src/config/config_keys.cpp).
mocap_add_test(mocap_config_keys_doc_test server SOURCES config_keys_doc_test.cpp LIBS mocap::server_core yaml-cpp)
target_include_directories(mocap_config_keys_doc_test PRIVATE ${MOCAP_SERVER_PRIVATE_INCLUDE})
target_compile_definitions(mocap_config_keys_doc_test PRIVATE MOCAP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
