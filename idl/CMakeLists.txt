include(${PROJECT_SOURCE_DIR}/cmake/MocapIdl.cmake)

# Wire types, generated at build time into the build tree.
mocap_add_idl(mocap_idl ${CMAKE_CURRENT_SOURCE_DIR}/mocap
  Common.idl ImuSample.idl SegmentState.idl ServerStatus.idl Command.idl Calibration.idl)
add_library(mocap::idl ALIAS mocap_idl)

# ROS 2's message types in ROS 2's DDS naming (docs/ros2.md): mocap-ros2 publishes them, mocapd reads
# sensor_msgs/Imu and MagneticField; the Cyclone DDS interop tests build their C types from the same files.
set(MOCAP_ROS2_IDL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/ros2 CACHE INTERNAL "the ROS 2 message IDL")
set(MOCAP_ROS2_IDL_FILES Time_.idl Header_.idl Vector3_.idl Quaternion_.idl Transform_.idl
    TransformStamped_.idl TFMessage_.idl Imu_.idl MagneticField_.idl JointState_.idl CACHE INTERNAL "")
mocap_add_idl(mocap_ros2_idl ${MOCAP_ROS2_IDL_DIR} ${MOCAP_ROS2_IDL_FILES})
add_library(mocap::ros2_idl ALIAS mocap_ros2_idl)
