# Label "dds": mocap-web over HTTP/WebSocket (http_test.mjs; who may connect: access_test.mjs; a hostile
# status: hostile_status_test.mjs) and in Debian's Chromium driven by playwright-core (viewer_test.mjs; a
# daemon of two actors: actors_test.mjs), with real mocapd and mocap-sim processes. playwright-core comes from
# the npm registry at build time (npm ci of the committed lock into the build tree); it never downloads a
# browser. Output: build-dir/tests/web/out/viewer (logs, mocap-web.png) and out/http.
find_program(MOCAP_NODE node)
find_program(MOCAP_CHROMIUM NAMES chromium chromium-browser)
if(NOT MOCAP_NODE OR NOT MOCAP_CHROMIUM)
  message(FATAL_ERROR "the mocap-web tests need node and chromium: run scripts/install-deps.sh")
endif()

set(npm_dir ${CMAKE_CURRENT_BINARY_DIR}/npm)
mocap_npm_ci(playwright_stamp ${CMAKE_CURRENT_SOURCE_DIR} ${npm_dir} "playwright-core for the mocap-web tests")
add_custom_target(mocap_web_test_npm ALL DEPENDS ${playwright_stamp})

# A stray publisher of mocap/v3/status with invalid UTF-8 in every name (hostile_status_test.mjs).
add_executable(mocap_web_hostile_status hostile_status.cpp)
target_link_libraries(mocap_web_hostile_status PRIVATE mocap::clients_dds mocap::dds mocap::warnings)

set(out ${CMAKE_CURRENT_BINARY_DIR}/out)
set(test_env
  MOCAPD=$<TARGET_FILE:mocapd>
  MOCAP_SIM=$<TARGET_FILE:mocap-sim>
  MOCAP_WEB=$<TARGET_FILE:mocap-web>
  MOCAP_WEB_HOSTILE_STATUS=$<TARGET_FILE:mocap_web_hostile_status>
  MOCAP_WEB_PAGE_INDEX=${MOCAP_WEB_PAGE_DIR}/index.html
  MOCAP_CONFIG=${PROJECT_SOURCE_DIR}/config/full_body.yaml
  MOCAP_CONFIG_DIR=${PROJECT_SOURCE_DIR}/config
  MOCAP_WEB_NODE_MODULES=${npm_dir}/node_modules
  CHROMIUM=${MOCAP_CHROMIUM}
  MOCAP_WEB_TEST_OUT=${out}
  MOCAP_SANITIZER_SLOWDOWN=${MOCAP_SANITIZER_SLOWDOWN})
add_test(NAME WebServer.Http COMMAND ${MOCAP_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/http_test.mjs)
add_test(NAME WebViewer.Browser COMMAND ${MOCAP_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.mjs)
add_test(NAME WebViewer.Actors COMMAND ${MOCAP_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/actors_test.mjs)
# The same with actor names a page could trip over ("__proto__", HTML markup), which mocapd accepts.
add_test(NAME WebViewer.ActorsHostileNames COMMAND ${MOCAP_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/actors_test.mjs hostile-names)
add_test(NAME WebServer.Access COMMAND ${MOCAP_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/access_test.mjs)
add_test(NAME WebServer.HostileStatus COMMAND ${MOCAP_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/hostile_status_test.mjs)
add_test(NAME WebServer.Slowloris COMMAND ${MOCAP_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/slowloris_test.mjs)
set(index 0)
foreach(test WebServer.Http WebViewer.Browser WebViewer.Actors WebViewer.ActorsHostileNames WebServer.Access
             WebServer.HostileStatus WebServer.Slowloris)
  mocap_test_domain(domain kWebDomains ${index})
  math(EXPR timeout "60 * ${MOCAP_SANITIZER_SLOWDOWN}")
  set_tests_properties(${test} PROPERTIES LABELS dds TIMEOUT ${timeout}
                       ENVIRONMENT "${test_env};MOCAP_TEST_DOMAIN=${domain}")
  math(EXPR index "${index} + 1")
endforeach()
set_tests_properties(WebViewer.Browser PROPERTIES TIMEOUT 150)
set_tests_properties(WebViewer.Actors WebViewer.ActorsHostileNames PROPERTIES TIMEOUT 90)

# The JSON contract with the page, without DDS traffic or a browser.
mocap_add_test(mocap_web_json_tests clients SOURCES wire_json_test.cpp LIBS mocap_web_json)
# Who may connect (Host, Origin, token, token file) and the rate limit, without sockets.
mocap_add_test(mocap_web_access_tests clients SOURCES access_test.cpp LIBS mocap_web_access)
# The I/O thread against throwing handlers, with Beast's client on 127.0.0.1 (no DDS).
mocap_add_test(mocap_web_server_tests clients SOURCES web_server_test.cpp LIBS mocap_web_server)
target_compile_definitions(mocap_web_server_tests PRIVATE MOCAP_WEB_PAGE_DIR="${MOCAP_WEB_PAGE_DIR}")
add_dependencies(mocap_web_server_tests mocap_web_page)
