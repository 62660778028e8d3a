find_package(utf8cpp REQUIRED)

# Names from the network made safe to show (escaped) and checked before use (name_problem): for mocapd and
# every client, without the server's configuration or DDS.
add_library(mocap_text STATIC src/names.cpp)
add_library(mocap::text ALIAS mocap_text)
target_include_directories(mocap_text PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mocap_text PRIVATE utf8cpp mocap::warnings)
target_compile_features(mocap_text PUBLIC cxx_std_20)
