# mocap_add_idl(TARGET IDL_DIR FILES...): generates C++ for the IDL files into the build tree with
# fastddsgen (never committed) and builds them into the static library TARGET.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(MOCAP_FASTDDSGEN fastddsgen REQUIRED)

# The generated headers #error on a Fast DDS API mismatch; checking here names the cause earlier.
execute_process(COMMAND ${MOCAP_FASTDDSGEN} -version OUTPUT_VARIABLE _mocap_gen_version
                ERROR_VARIABLE _mocap_gen_version RESULT_VARIABLE _mocap_gen_rc)
if(NOT _mocap_gen_rc EQUAL 0 OR NOT _mocap_gen_version MATCHES "version 2\\.")
  message(FATAL_ERROR "fastddsgen 2.x (Debian 12: 2.3, paired with Fast DDS 2.9) required, got: ${_mocap_gen_version}")
endif()
string(STRIP "${_mocap_gen_version}" _mocap_gen_version)
message(STATUS "IDL generator: ${_mocap_gen_version}")

function(mocap_add_idl target idl_dir)
  set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
  set(idl_paths)
  set(outputs)
  foreach(idl ${ARGN})
    get_filename_component(name ${idl} NAME_WE)
    list(APPEND idl_paths ${idl_dir}/${idl})
    list(APPEND outputs ${gen_dir}/${name}.h ${gen_dir}/${name}.cxx
                        ${gen_dir}/${name}PubSubTypes.h ${gen_dir}/${name}PubSubTypes.cxx)
  endforeach()
  # One command for all files: fastddsgen also regenerates included files, so separate commands
  # would write the same outputs concurrently. -cs: identifiers are case-sensitive, as IDL 4 says (ROS 2's
  # `Transform_ transform_` is otherwise a redefinition); the mocap types generate the same either way.
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
    COMMAND ${MOCAP_FASTDDSGEN} -cs -replace -d ${gen_dir} -I ${idl_dir} ${idl_paths}
    DEPENDS ${idl_paths}
    COMMENT "fastddsgen ${ARGN}"
    VERBATIM)
  add_library(${target} STATIC ${outputs})
  # Every generated source parses the same Fast DDS and Fast CDR headers, which cost more than the code
  # itself: compiled in two translation units per library (one per core of the CI machine), they are parsed
  # twice instead of once per file.
  list(LENGTH outputs output_count)
  math(EXPR batch_size "(${output_count} / 2 + 1) / 2")  # half the outputs are sources
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${batch_size})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${gen_dir}>)
  # mocap::warnings also carries the sanitizer and fuzzing instrumentation (MOCAP_SANITIZE, MOCAP_FUZZ):
  # the generated (de)serialisation is where hostile bytes are parsed first, so it is instrumented too.
  target_link_libraries(${target} PUBLIC fastrtps fastcdr PRIVATE mocap::warnings)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
