# Clients: the CSV layout, the BROAD metrics, and mocap-eval run as a program.
find_package(nlohmann_json 3 REQUIRED)
find_package(Python3 COMPONENTS Interpreter)

mocap_add_test(clients_common_test clients
  SOURCES broad_metrics_test.cpp trial_csv_test.cpp
  LIBS mocap::clients_common)

mocap_add_test(mocap_eval_test clients
  SOURCES mocap_eval_test.cpp
  LIBS mocap::clients_common nlohmann_json::nlohmann_json)
# The test runs the program, so it must be built first; the compile definition alone does not order them.
add_dependencies(mocap_eval_test mocap-eval)
target_compile_definitions(mocap_eval_test PRIVATE
  MOCAP_EVAL_EXE="$<TARGET_FILE:mocap-eval>"
  MOCAP_PYTHON3="${Python3_EXECUTABLE}"
  MOCAP_BROAD_METRICS_PY="${PROJECT_SOURCE_DIR}/tools/broad_metrics.py")

# BROAD regression (label "broad"): the default filter's accuracy on the development trials; skips
# without them.
mocap_add_test(mocap_broad_regression_test broad COST 90 SOURCES broad_regression_test.cpp LIBS mocap::clients_common)

# The simulated actor and its IMUs against their truth, and the root's motion estimated from them (no DDS).
mocap_add_test(mocap_simulator_test clients SOURCES simulator_test.cpp root_motion_test.cpp LIBS mocap::clients_common)

# mocap-sim → mocapd over SHM in its own domain (label "dds"): in place, and walking across the room.
if(MOCAP_BUILD_SERVER)
  mocap_add_test(mocap_sim_chain_test dds SOURCES sim_chain_test.cpp walk_chain_test.cpp
    LIBS mocap::clients_dds mocap::clients_common mocap::dds)
  target_include_directories(mocap_sim_chain_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/server/support)
  target_compile_definitions(mocap_sim_chain_test PRIVATE
    MOCAP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
    MOCAPD_EXE="$<TARGET_FILE:mocapd>"
    MOCAP_SIM_EXE="$<TARGET_FILE:mocap-sim>")
  add_dependencies(mocap_sim_chain_test mocapd mocap-sim)

  # The skeleton proof: calibration, frames, joints and positions against the sim's truth (label "dds").
  mocap_add_test(mocap_skeleton_proof_test dds COST 60 RESOURCE_LOCK realtime_chain SOURCES skeleton_proof_test.cpp
    LIBS mocap::clients_dds mocap::clients_common mocap::dds)
  target_include_directories(mocap_skeleton_proof_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/server/support)
  target_compile_definitions(mocap_skeleton_proof_test PRIVATE
    MOCAP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
    MOCAPD_EXE="$<TARGET_FILE:mocapd>"
    MOCAP_SIM_EXE="$<TARGET_FILE:mocap-sim>"
    MOCAP_COMMAND_EXE="$<TARGET_FILE:mocap-command>")
  add_dependencies(mocap_skeleton_proof_test mocapd mocap-sim mocap-command)

  # Two actors in one mocapd, each calibrated and turned on its own (label "dds").
  mocap_add_test(mocap_two_actors_test dds RESOURCE_LOCK realtime_chain SOURCES two_actors_test.cpp
    LIBS mocap::clients_dds mocap::clients_common mocap::dds mocap::server_core)
  target_include_directories(mocap_two_actors_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/server/support)
  target_compile_definitions(mocap_two_actors_test PRIVATE
    MOCAP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
    MOCAPD_EXE="$<TARGET_FILE:mocapd>"
    MOCAP_SIM_EXE="$<TARGET_FILE:mocap-sim>"
    MOCAP_COMMAND_EXE="$<TARGET_FILE:mocap-command>")
  add_dependencies(mocap_two_actors_test mocapd mocap-sim mocap-command)
endif()
