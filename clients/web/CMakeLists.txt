# mocap-web: DDS subscriber + HTTP/WebSocket server (Boost.Beast, one translation unit) + the page.
# three.js comes from the npm registry at build time (npm ci of the committed lock into the build tree);
# nothing is fetched when mocap-web runs.
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
find_program(MOCAP_NPM npm)
if(NOT MOCAP_NPM)
  message(FATAL_ERROR "mocap-web needs npm for three.js: run scripts/install-deps.sh")
endif()

# Who may connect (Host, Origin, token): plain string checks, unit-tested without Beast.
add_library(mocap_web_access STATIC src/access.cpp)
target_include_directories(mocap_web_access PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mocap_web_access PRIVATE mocap::warnings)
target_compile_features(mocap_web_access PUBLIC cxx_std_20)

# The only target that includes Beast.
add_library(mocap_web_server STATIC src/web_server.cpp)
target_link_libraries(mocap_web_server PUBLIC mocap_web_access Boost::headers Threads::Threads
                      PRIVATE mocap::text spdlog::spdlog mocap::warnings)
target_compile_features(mocap_web_server PUBLIC cxx_std_20)

add_library(mocap_web_json STATIC src/wire_json.cpp)
target_include_directories(mocap_web_json PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mocap_web_json PUBLIC mocap::idl nlohmann_json::nlohmann_json PRIVATE mocap::clients_dds mocap::warnings)
target_compile_features(mocap_web_json PUBLIC cxx_std_20)

# mocap_npm_ci(STAMP_VAR SOURCE_DIR DEST_DIR WHAT): `npm ci` of SOURCE_DIR's package.json and committed lock
# into DEST_DIR (never the source tree), install scripts off; STAMP_VAR names the file to depend on.
function(mocap_npm_ci stamp_var source_dir dest_dir what)
  add_custom_command(
    OUTPUT ${dest_dir}/npm-ci.stamp
    COMMAND ${CMAKE_COMMAND} -E make_directory ${dest_dir}
    COMMAND ${CMAKE_COMMAND} -E copy ${source_dir}/package.json ${source_dir}/package-lock.json ${dest_dir}
    COMMAND ${MOCAP_NPM} ci --no-audit --no-fund --ignore-scripts --loglevel=error
    COMMAND ${CMAKE_COMMAND} -E touch ${dest_dir}/npm-ci.stamp
    WORKING_DIRECTORY ${dest_dir}
    DEPENDS ${source_dir}/package.json ${source_dir}/package-lock.json
    COMMENT "npm ci: ${what}"
    VERBATIM)
  set(${stamp_var} ${dest_dir}/npm-ci.stamp PARENT_SCOPE)
endfunction()

# The page, assembled in the build tree: our files plus three.js's module build and OrbitControls (its import
# of 'three' made relative: the page has no import map, see relative_import.cmake).
set(MOCAP_WEB_PAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/www CACHE INTERNAL "mocap-web's page")
set(npm_dir ${CMAKE_CURRENT_BINARY_DIR}/npm)
mocap_npm_ci(three_stamp ${CMAKE_CURRENT_SOURCE_DIR} ${npm_dir} "three.js for mocap-web")

set(page_sources index.html style.css app.js scene.js plot.js)
set(page_outputs)
foreach(file ${page_sources})
  add_custom_command(
    OUTPUT ${MOCAP_WEB_PAGE_DIR}/${file}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/www/${file} ${MOCAP_WEB_PAGE_DIR}/${file}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/www/${file}
    VERBATIM)
  list(APPEND page_outputs ${MOCAP_WEB_PAGE_DIR}/${file})
endforeach()
set(three ${npm_dir}/node_modules/three)
set(vendor ${MOCAP_WEB_PAGE_DIR}/vendor/three)
add_custom_command(
  OUTPUT ${vendor}/three.module.js ${vendor}/three.core.js ${vendor}/addons/controls/OrbitControls.js
         ${vendor}/LICENSE
  COMMAND ${CMAKE_COMMAND} -E make_directory ${vendor}/addons/controls
  COMMAND ${CMAKE_COMMAND} -E copy ${three}/build/three.module.js ${three}/build/three.core.js ${three}/LICENSE
          ${vendor}
  COMMAND ${CMAKE_COMMAND} -DIN=${three}/examples/jsm/controls/OrbitControls.js
          -DOUT=${vendor}/addons/controls/OrbitControls.js -DSPECIFIER=three -DPATH=../../three.module.js
          -P ${CMAKE_CURRENT_SOURCE_DIR}/relative_import.cmake
  DEPENDS ${three_stamp} ${CMAKE_CURRENT_SOURCE_DIR}/relative_import.cmake
  COMMENT "mocap-web page: three.js module build"
  VERBATIM)
add_custom_target(mocap_web_page ALL
  DEPENDS ${page_outputs} ${vendor}/three.module.js ${vendor}/three.core.js
          ${vendor}/addons/controls/OrbitControls.js ${vendor}/LICENSE)

mocap_add_program(mocap-web src/main.cpp)
target_link_libraries(mocap-web PRIVATE mocap_web_server mocap_web_json mocap::clients_dds spdlog::spdlog
                      mocap::warnings)
target_compile_definitions(mocap-web PRIVATE MOCAP_WEB_ROOT="${MOCAP_WEB_PAGE_DIR}")
add_dependencies(mocap-web mocap_web_page)
