# libFuzzer targets (MOCAP_FUZZ=ON, clang; scripts/fuzz.sh builds and runs them). Adding one is one line:
#   mocap_add_fuzzer(NAME SOURCES NAME_fuzz.cpp LIBS mocap::... [INCLUDES dir...] [DICT dict/NAME.dict])
# builds NAME_fuzz from SOURCES, seeds it with corpus/NAME/ and lists it in fuzzers.txt for fuzz.sh.
add_custom_target(mocap_fuzzers)

function(mocap_add_fuzzer name)
  cmake_parse_arguments(ARG "" "DICT" "SOURCES;LIBS;INCLUDES" ${ARGN})
  add_executable(${name}_fuzz ${ARG_SOURCES})
  target_include_directories(${name}_fuzz PRIVATE ${ARG_INCLUDES})
  target_link_libraries(${name}_fuzz PRIVATE ${ARG_LIBS} mocap::warnings)
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  add_dependencies(mocap_fuzzers ${name}_fuzz)
  if(ARG_DICT)
    set(dict ${CMAKE_CURRENT_SOURCE_DIR}/${ARG_DICT})
  else()
    set(dict -)
  endif()
  set_property(GLOBAL APPEND PROPERTY MOCAP_FUZZERS
               "${name} $<TARGET_FILE:${name}_fuzz> ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${dict}")
endfunction()

mocap_add_fuzzer(config SOURCES config_fuzz.cpp LIBS mocap::server_core DICT dict/yaml.dict)
mocap_add_fuzzer(calibration_file SOURCES calibration_file_fuzz.cpp LIBS mocap::server_core DICT dict/yaml.dict)
# A mocap/imu payload through the content filter, the type support, the ingest checks and the filter bank.
find_package(utf8cpp REQUIRED)
mocap_add_fuzzer(imu_sample SOURCES imu_sample_fuzz.cpp LIBS mocap::server_dds utf8cpp INCLUDES ${MOCAP_SERVER_PRIVATE_INCLUDE} DICT dict/imu_sample.dict)

# A trial or recording CSV as mocap-replay, mocap-eval and the CSV import read it from disk.
mocap_add_fuzzer(trial_csv SOURCES trial_csv_fuzz.cpp LIBS mocap::clients_common mocap::server_core)
# A browser's WebSocket message as mocap-web's I/O thread parses it, and the refusal it replies with.
mocap_add_fuzzer(web_message SOURCES web_message_fuzz.cpp LIBS mocap_web_json mocap::server_core DICT dict/web_message.dict)

# For scripts/fuzz.sh, one fuzzer a line: name, executable, seed corpus, dictionary (- for none).
get_property(fuzzers GLOBAL PROPERTY MOCAP_FUZZERS)
list(JOIN fuzzers "\n" lines)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/fuzzers.txt CONTENT "${lines}\n")
