mocap_add_test(mocap_server_core_tests server
  SOURCES config_test.cpp ingest_test.cpp filter_bank_test.cpp
  LIBS mocap::server_core mocap::clients_common)
target_compile_definitions(mocap_server_core_tests PRIVATE MOCAP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
