# Label "dds": mocap-web over HTTP/WebSocket (http_test.mjs) and in Debian's Chromium driven by
# playwright-core (viewer_test.mjs), with real mocapd and mocap-sim processes. playwright-core comes from
# the npm registry at build time (npm ci of the committed lock into the build tree); it never downloads a
# browser. Output: build-dir/tests/web/out/viewer (logs, mocap-web.png) and out/http.
find_program(MOCAP_NODE node)
find_program(MOCAP_CHROMIUM NAMES chromium chromium-browser)
if(NOT MOCAP_NODE OR NOT MOCAP_CHROMIUM)
  message(FATAL_ERROR "the mocap-web tests need node and chromium: run scripts/install-deps.sh")
endif()

set(npm_dir ${CMAKE_CURRENT_BINARY_DIR}/npm)
add_custom_command(
  OUTPUT ${npm_dir}/npm-ci.stamp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${npm_dir}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package.json
          ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json ${npm_dir}
  COMMAND ${MOCAP_NPM} ci --no-audit --no-fund --ignore-scripts --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${npm_dir}/npm-ci.stamp
  WORKING_DIRECTORY ${npm_dir}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  COMMENT "npm ci: playwright-core for the mocap-web browser test"
  VERBATIM)
add_custom_target(mocap_web_test_npm ALL DEPENDS ${npm_dir}/npm-ci.stamp)

set(out ${CMAKE_CURRENT_BINARY_DIR}/out)
set(test_env
  MOCAPD=$<TARGET_FILE:mocapd>
  MOCAP_SIM=$<TARGET_FILE:mocap-sim>
  MOCAP_WEB=$<TARGET_FILE:mocap-web>
  MOCAP_WEB_PAGE_INDEX=${MOCAP_WEB_PAGE_DIR}/index.html
  MOCAP_CONFIG=${PROJECT_SOURCE_DIR}/config/full_body.yaml
  MOCAP_WEB_NODE_MODULES=${npm_dir}/node_modules
  CHROMIUM=${MOCAP_CHROMIUM}
  MOCAP_WEB_TEST_OUT=${out})
add_test(NAME WebServer.Http COMMAND ${MOCAP_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/http_test.mjs)
add_test(NAME WebViewer.Browser COMMAND ${MOCAP_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.mjs)
set_tests_properties(WebServer.Http PROPERTIES LABELS dds TIMEOUT 60 ENVIRONMENT "${test_env}")
set_tests_properties(WebViewer.Browser PROPERTIES LABELS dds TIMEOUT 150 ENVIRONMENT "${test_env}")

# The JSON contract with the page, without DDS traffic or a browser.
mocap_add_test(mocap_web_json_tests clients SOURCES wire_json_test.cpp LIBS mocap_web_json)
