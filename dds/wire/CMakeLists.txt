# Where the generated IDL types meet the filters' and the server's plain types: mocapd and every DDS client
# convert through it, without the daemon's library.
add_library(mocap_wire STATIC src/ros2_wire.cpp src/wire.cpp)
add_library(mocap::wire ALIAS mocap_wire)
target_include_directories(mocap_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mocap_wire PUBLIC mocap::idl mocap::ros2_idl mocap::filters mocap::server_states
                      PRIVATE mocap::text mocap::warnings)
target_compile_features(mocap_wire PUBLIC cxx_std_20)
