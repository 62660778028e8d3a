# The DDS runtime every DDS program shares (mocap::dds, and its plain QoS structs mocap::dds_spec), and the
# conversions between the generated wire types and the project's own (mocap::wire). The types themselves
# are generated from idl/.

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

add_subdirectory(wire)
