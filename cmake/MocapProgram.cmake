# mocap_add_tool(NAME SOURCES...): a lab instrument (bench/): an executable listed in the global property
# MOCAP_PROGRAMS, which the conventions test walks so that no program escapes the exit-code table and
# --version, but not installed, since it measures the build tree it comes from (mocap-bench starts that
# tree's mocapd and mocap-relay).
function(mocap_add_tool name)
  add_executable(${name} ${ARGN})
  set_property(GLOBAL APPEND PROPERTY MOCAP_PROGRAMS ${name})
endfunction()

# mocap_add_program(NAME SOURCES...): one of the programs a user runs (mocapd, the clients): a tool that is
# also installed to bin/.
function(mocap_add_program name)
  mocap_add_tool(${name} ${ARGN})
  install(TARGETS ${name} RUNTIME DESTINATION bin)
endfunction()
