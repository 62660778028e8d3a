# Filter tests (label "filters"): closed forms, Jacobians, properties and convergence on simulated traces.
add_subdirectory(${PROJECT_SOURCE_DIR}/tests/support ${PROJECT_BINARY_DIR}/tests/support)

mocap_add_test(mocap_quaternion_test filters SOURCES quaternion_test.cpp LIBS mocap::filters mocap::test_support)
mocap_add_test(mocap_euler_test filters SOURCES euler_test.cpp LIBS mocap::filters mocap::test_support)
mocap_add_test(mocap_ekf_models_jacobian_test filters
  SOURCES ekf_models_jacobian_test.cpp LIBS mocap::filters mocap::test_support)
mocap_add_test(mocap_two_stage_ekf_test filters SOURCES two_stage_ekf_test.cpp LIBS mocap::filters mocap::test_support)
mocap_add_test(mocap_robust_two_stage_ekf_test filters
  SOURCES robust_two_stage_ekf_test.cpp LIBS mocap::filters mocap::test_support)
mocap_add_test(mocap_robust_two_stage_ekf_startup_test filters
  SOURCES robust_two_stage_ekf_startup_test.cpp LIBS mocap::filters mocap::test_support)
mocap_add_test(mocap_ekf_noise_params_test filters SOURCES ekf_noise_params_test.cpp LIBS mocap::filters)
mocap_add_test(mocap_single_ekf_test filters SOURCES single_ekf_test.cpp LIBS mocap::filters mocap::test_support)
mocap_add_test(mocap_madgwick_test filters SOURCES madgwick_test.cpp LIBS mocap::filters mocap::test_support)
mocap_add_test(mocap_orientation_filter_test filters
  SOURCES orientation_filter_test.cpp LIBS mocap::filters mocap::test_support)
# Its own executable: it replaces the global operator new, which AddressSanitizer owns in a sanitizer build
# (scripts/sanitize.sh), so it is built only without one.
if(NOT MOCAP_SANITIZE)
  mocap_add_test(mocap_no_alloc_test filters SOURCES no_alloc_test.cpp LIBS mocap::filters mocap::test_support)
endif()
mocap_add_test(mocap_two_stage_ekf_reference_test filters
  SOURCES two_stage_ekf_reference_test.cpp ${PROJECT_SOURCE_DIR}/tests/reference/two_stage_ekf_reference.cpp
  LIBS mocap::filters mocap::test_support)
target_include_directories(mocap_two_stage_ekf_reference_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/reference)
mocap_add_test(mocap_attitude_bias_covariance_test filters
  SOURCES attitude_bias_covariance_test.cpp LIBS mocap::filters mocap::test_support)
target_include_directories(mocap_attitude_bias_covariance_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/reference)
mocap_add_test(mocap_simulated_motion_test filters SOURCES simulated_motion_test.cpp LIBS mocap::test_support)
