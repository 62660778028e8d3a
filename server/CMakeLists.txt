find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Config, ingest checks and filter bank: no DDS include, so it is tested without DDS.
add_library(mocap_server_core STATIC
  src/config.cpp
  src/config_print.cpp
  src/filter_bank.cpp
  src/ingest.cpp)
add_library(mocap::server_core ALIAS mocap_server_core)
target_include_directories(mocap_server_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mocap_server_core PUBLIC mocap::filters mocap::dds_spec PRIVATE yaml-cpp mocap::warnings)
target_compile_features(mocap_server_core PUBLIC cxx_std_20)
