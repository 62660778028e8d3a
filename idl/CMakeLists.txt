include(${PROJECT_SOURCE_DIR}/cmake/MocapIdl.cmake)

# Wire types, generated at build time into the build tree.
mocap_add_idl(mocap_idl ${CMAKE_CURRENT_SOURCE_DIR}/mocap
  Common.idl ImuSample.idl SegmentState.idl ServerStatus.idl Command.idl Calibration.idl)
add_library(mocap::idl ALIAS mocap_idl)

# QoS/transport choices as plain data, usable without Fast DDS (the server's config loader).
add_library(mocap_dds_spec INTERFACE)
add_library(mocap::dds_spec ALIAS mocap_dds_spec)
target_include_directories(mocap_dds_spec INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)

# The small DDS helper library: RAII participant, QoS/transport mapping, topic names.
add_library(mocap_dds STATIC
  src/crashed_shm_ports.cpp
  src/participant.cpp
  src/peer_identities.cpp
  src/qos.cpp
  src/well_formed_filter.cpp)
add_library(mocap::dds ALIAS mocap_dds)
target_include_directories(mocap_dds PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mocap_dds PUBLIC mocap::dds_spec mocap::idl fastrtps PRIVATE mocap::warnings)
target_compile_features(mocap_dds PUBLIC cxx_std_20)

# ROS 2's message types in ROS 2's DDS naming (README.md, "ROS 2"): mocap-ros2 publishes them, mocapd reads
# sensor_msgs/Imu and MagneticField; the Cyclone DDS interop tests build their C types from the same files.
set(MOCAP_ROS2_IDL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/ros2 CACHE INTERNAL "the ROS 2 message IDL")
set(MOCAP_ROS2_IDL_FILES Time_.idl Header_.idl Vector3_.idl Quaternion_.idl Transform_.idl
    TransformStamped_.idl TFMessage_.idl Imu_.idl MagneticField_.idl JointState_.idl CACHE INTERNAL "")
mocap_add_idl(mocap_ros2_idl ${MOCAP_ROS2_IDL_DIR} ${MOCAP_ROS2_IDL_FILES})
add_library(mocap::ros2_idl ALIAS mocap_ros2_idl)
