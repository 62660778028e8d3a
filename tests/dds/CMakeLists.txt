# Label "dds": SHM only, one domain range per test (tests/dds/dds_test_support.hpp).
mocap_add_test(mocap_dds_tests dds
  SOURCES batch_filter_test.cpp calibration_topic_test.cpp command_type_test.cpp config_reload_test.cpp loopback_test.cpp
          crashed_shm_ports_test.cpp partitions_test.cpp pipeline_test.cpp qos_test.cpp
  LIBS mocap::server_dds mocap::clients_common)
target_include_directories(mocap_dds_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/server/support ${MOCAP_SERVER_PRIVATE_INCLUDE})
target_compile_definitions(mocap_dds_tests PRIVATE
  MOCAP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
  MOCAPD_EXE="$<TARGET_FILE:mocapd>"
  MOCAP_REPLAY_EXE="$<TARGET_FILE:mocap-replay>"
  MOCAP_RECORD_EXE="$<TARGET_FILE:mocap-record>"
  MOCAP_ECHO_EXE="$<TARGET_FILE:mocap-echo>"
  MOCAP_SIM_EXE="$<TARGET_FILE:mocap-sim>")
find_program(MOCAP_FAST_DISCOVERY_SERVER fast-discovery-server REQUIRED)
target_compile_definitions(mocap_dds_tests PRIVATE FAST_DISCOVERY_SERVER_EXE="${MOCAP_FAST_DISCOVERY_SERVER}")
add_dependencies(mocap_dds_tests mocapd mocap-replay mocap-record mocap-echo mocap-sim)
if(TARGET mocap-eval)
  target_compile_definitions(mocap_dds_tests PRIVATE MOCAP_EVAL_EXE="$<TARGET_FILE:mocap-eval>")
  add_dependencies(mocap_dds_tests mocap-eval)
endif()
