# mocap::warnings: the project's warning set as an INTERFACE target, so no global flags are needed.
add_library(mocap_warnings INTERFACE)
add_library(mocap::warnings ALIAS mocap_warnings)
target_compile_options(mocap_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wdouble-promotion -Wshadow
  $<$<BOOL:${MOCAP_WERROR}>:-Werror>)

# Sanitizers for every project target (each links mocap::warnings): a comma-separated list such as
# "address,undefined" (scripts/sanitize.sh), or "thread". Undefined behaviour stops the program at the first
# report instead of printing and going on, so a test cannot pass over it.
set(MOCAP_SANITIZE "" CACHE STRING "Sanitizers to build with: address, undefined, address,undefined, thread or empty")
if(MOCAP_SANITIZE)
  string(REPLACE "," ";" _mocap_sanitizers "${MOCAP_SANITIZE}")
  foreach(_mocap_sanitizer IN LISTS _mocap_sanitizers)
    if(NOT _mocap_sanitizer MATCHES "^(address|undefined|thread|leak)$")
      message(FATAL_ERROR "MOCAP_SANITIZE: unknown sanitizer '${_mocap_sanitizer}' (address, undefined, thread, leak)")
    endif()
  endforeach()
  if("thread" IN_LIST _mocap_sanitizers AND "address" IN_LIST _mocap_sanitizers)
    message(FATAL_ERROR "MOCAP_SANITIZE: thread and address cannot be combined")
  endif()
  target_compile_options(mocap_warnings INTERFACE -fsanitize=${MOCAP_SANITIZE} -fno-omit-frame-pointer)
  if("undefined" IN_LIST _mocap_sanitizers)
    target_compile_options(mocap_warnings INTERFACE -fno-sanitize-recover=undefined)
  endif()
  target_link_options(mocap_warnings INTERFACE -fsanitize=${MOCAP_SANITIZE})
endif()
