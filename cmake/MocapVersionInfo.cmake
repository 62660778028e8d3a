# cmake -P script: writes TEMPLATE to OUTPUT with the tree's `git describe` (or MOCAP_GIT_DESCRIBE when
# given, e.g. by a container build without .git), touching OUTPUT only when its text changes.
if(NOT MOCAP_GIT_DESCRIBE)
  execute_process(COMMAND git describe --always --dirty --tags
                  WORKING_DIRECTORY ${SOURCE_DIR}
                  OUTPUT_VARIABLE MOCAP_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE rc ERROR_QUIET)
  if(NOT rc EQUAL 0 OR NOT MOCAP_GIT_DESCRIBE)
    set(MOCAP_GIT_DESCRIBE "unknown")
  endif()
endif()
configure_file(${TEMPLATE} ${OUTPUT} @ONLY)
