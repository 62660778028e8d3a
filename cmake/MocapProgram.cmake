# mocap_add_program(NAME SOURCES...): one of the programs a user runs (mocapd, the clients): an executable
# installed to bin/ and listed in the global property MOCAP_PROGRAMS, which the conventions test walks so
# that no program escapes the exit-code table and --version.
function(mocap_add_program name)
  add_executable(${name} ${ARGN})
  install(TARGETS ${name} RUNTIME DESTINATION bin)
  set_property(GLOBAL APPEND PROPERTY MOCAP_PROGRAMS ${name})
endfunction()
