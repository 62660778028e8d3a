# mocap::warnings: the project's warning set as an INTERFACE target, so no global flags are needed.
add_library(mocap_warnings INTERFACE)
add_library(mocap::warnings ALIAS mocap_warnings)
target_compile_options(mocap_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wdouble-promotion -Wshadow
  $<$<BOOL:${MOCAP_WERROR}>:-Werror>)

set(MOCAP_SANITIZE "" CACHE STRING "Sanitizer to build with: address, undefined, thread or empty")
if(MOCAP_SANITIZE)
  target_compile_options(mocap_warnings INTERFACE -fsanitize=${MOCAP_SANITIZE} -fno-omit-frame-pointer)
  target_link_options(mocap_warnings INTERFACE -fsanitize=${MOCAP_SANITIZE})
endif()
