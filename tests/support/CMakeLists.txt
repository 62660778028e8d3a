# The test support library: the IMU simulator, shared by the filter tests and the filter benchmark. Added
# from either (whichever comes first), since the benchmark builds without the tests.
add_library(mocap_test_support STATIC simulated_motion.cpp)
add_library(mocap::test_support ALIAS mocap_test_support)
target_include_directories(mocap_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mocap_test_support PUBLIC mocap::filters PRIVATE mocap::warnings)
