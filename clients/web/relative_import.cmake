# cmake -DIN=FILE -DOUT=FILE -DSPECIFIER=NAME -DPATH=RELATIVE -P relative_import.cmake
# Copies a vendored ES module, its imports of the bare SPECIFIER (e.g. 'three') turned into the relative
# PATH of the served copy. The page then needs no import map, which would be an inline script: mocap-web's
# Content-Security-Policy allows none. Fails if the module imports nothing by that name (a new three.js
# that spells it otherwise must be looked at, not served broken).
file(READ "${IN}" text)
set(bare "from '${SPECIFIER}';")
string(FIND "${text}" "${bare}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${IN} has no import ${bare}")
endif()
string(REPLACE "${bare}" "from '${PATH}';" text "${text}")
file(WRITE "${OUT}" "${text}")
