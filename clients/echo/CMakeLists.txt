mocap_add_program(mocap-echo main.cpp)
target_link_libraries(mocap-echo PRIVATE mocap::clients_dds mocap::warnings)
