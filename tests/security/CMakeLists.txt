# DDS-Security (docs/security.md). The test PKI is made once at build time by scripts/make-pki.sh (the
# recipe under test): main/ holds the identities of every role, other/ a viewer of another CA, and
# main/viewer/key-encrypted.pem the viewer's key under a passphrase.
find_program(MOCAP_OPENSSL openssl REQUIRED)
set(MOCAP_TEST_PKI_DIR ${CMAKE_CURRENT_BINARY_DIR}/pki)
set(MOCAP_TEST_PKI_DIR ${MOCAP_TEST_PKI_DIR} PARENT_SCOPE)  # tests/loadbench's secure pass
file(GLOB permission_rules ${PROJECT_SOURCE_DIR}/config/security/permissions/*.xml)
add_custom_command(
  OUTPUT ${MOCAP_TEST_PKI_DIR}/made
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${MOCAP_TEST_PKI_DIR}
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/make-pki.sh ${MOCAP_TEST_PKI_DIR}/main mocapd sensor viewer operator bench
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/make-pki.sh ${MOCAP_TEST_PKI_DIR}/other viewer
  COMMAND ${MOCAP_OPENSSL} pkey -in ${MOCAP_TEST_PKI_DIR}/main/viewer/key.pem -aes256 -passout pass:secret
          -out ${MOCAP_TEST_PKI_DIR}/main/viewer/key-encrypted.pem
  COMMAND ${CMAKE_COMMAND} -E touch ${MOCAP_TEST_PKI_DIR}/made
  DEPENDS ${PROJECT_SOURCE_DIR}/scripts/make-pki.sh ${PROJECT_SOURCE_DIR}/config/security/governance.xml
          ${permission_rules}
  COMMENT "make-pki: the test PKI"
  VERBATIM)
add_custom_target(mocap_test_pki DEPENDS ${MOCAP_TEST_PKI_DIR}/made)

set(security_definitions
  MOCAP_TEST_PKI_DIR="${MOCAP_TEST_PKI_DIR}"
  MOCAP_SECURITY_TEMPLATES="${PROJECT_SOURCE_DIR}/config/security"
  MOCAP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")

# The security: section of the configuration; mocapd --check-config and a client as processes.
mocap_add_test(mocap_security_config_tests server
  SOURCES security_config_test.cpp
  LIBS mocap::server_core mocap::dds)
target_include_directories(mocap_security_config_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/server/support)
target_compile_definitions(mocap_security_config_tests PRIVATE ${security_definitions}
  MOCAPD_EXE="$<TARGET_FILE:mocapd>" MOCAP_ECHO_EXE="$<TARGET_FILE:mocap-echo>")
add_dependencies(mocap_security_config_tests mocap_test_pki mocapd mocap-echo)

# Between real processes over UDP on 127.0.0.1 (kSecurityDomains).
mocap_add_test(mocap_security_dds_tests dds
  SOURCES secure_chain_test.cpp access_control_test.cpp
  LIBS mocap::server_dds mocap::clients_common)
target_include_directories(mocap_security_dds_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/server/support
                           ${PROJECT_SOURCE_DIR}/tests/dds)
target_compile_definitions(mocap_security_dds_tests PRIVATE ${security_definitions}
  MOCAPD_EXE="$<TARGET_FILE:mocapd>"
  MOCAP_REPLAY_EXE="$<TARGET_FILE:mocap-replay>"
  MOCAP_RECORD_EXE="$<TARGET_FILE:mocap-record>"
  MOCAP_COMMAND_EXE="$<TARGET_FILE:mocap-command>"
  MOCAP_EVAL_EXE="$<TARGET_FILE:mocap-eval>")
add_dependencies(mocap_security_dds_tests mocap_test_pki mocapd mocap-replay mocap-record mocap-command mocap-eval)
