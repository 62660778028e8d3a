# The test support headers (matchers, filter checks and runs) over the simulator of mocap::clients_common.
add_library(mocap_test_support INTERFACE)
add_library(mocap::test_support ALIAS mocap_test_support)
target_include_directories(mocap_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mocap_test_support INTERFACE mocap::filters mocap::clients_common)
