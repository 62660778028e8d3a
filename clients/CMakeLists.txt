# Clients: offline tools (eval, bench) build without DDS; the DDS clients come with MOCAP_BUILD_SERVER.
add_subdirectory(common)
