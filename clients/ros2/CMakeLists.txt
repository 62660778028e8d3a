# mocap-ros2 and its library (the messages of one actor), which tests/ros2 also links.
find_package(spdlog REQUIRED)
add_library(mocap_ros2 STATIC src/actor_messages.cpp)
add_library(mocap::ros2 ALIAS mocap_ros2)
target_include_directories(mocap_ros2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mocap_ros2 PUBLIC mocap::wire mocap::text mocap::server_core PRIVATE mocap::warnings)

mocap_add_program(mocap-ros2 src/main.cpp)
target_link_libraries(mocap-ros2 PRIVATE mocap::ros2 mocap::clients_dds spdlog::spdlog mocap::warnings)
