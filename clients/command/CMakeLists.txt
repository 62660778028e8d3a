mocap_add_program(mocap-command main.cpp)
target_link_libraries(mocap-command PRIVATE mocap::clients_dds mocap::warnings)
