# mocap-eval: filters over CSV trials offline, BROAD metrics and parameter sweeps (no DDS).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

mocap_add_program(mocap-eval
  evaluation.cpp
  main.cpp
  report.cpp
  sweep.cpp)
target_link_libraries(mocap-eval PRIVATE
  mocap::clients_common mocap::program CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads mocap::warnings)
