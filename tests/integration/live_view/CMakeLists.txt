# The live view (`rsoi run --serve`) checked from outside: Foxglove's WebSocket client and CDR
# decoder, and the page in Debian's Chromium (playwright-core), by tests/interop/node/live_view.mjs.
# Real clock: each scenario runs the deployment for real seconds (RUN_SERIAL keeps them off each
# other's cores; none judges a timing).
find_program(RSOI_NODE_EXECUTABLE node REQUIRED)
set(RSOI_NODE_MODULES ${PROJECT_SOURCE_DIR}/build/node/node_modules CACHE PATH "node_modules of tests/interop/node")
find_program(RSOI_CHROMIUM chromium)
foreach(scenario IN ITEMS foxglove slow-clients page)
  if(scenario STREQUAL "page" AND NOT RSOI_CHROMIUM)
    message(STATUS "live view: Chromium not found (Debian package chromium): LiveView.page is not built")
    continue()
  endif()
  add_test(NAME LiveView.${scenario}
           COMMAND ${RSOI_NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/interop/node/live_view.mjs ${scenario}
                   --rsoi $<TARGET_FILE:rsoi>
                   --manifest ${CMAKE_CURRENT_SOURCE_DIR}/live_teleop.json
                   --out ${CMAKE_CURRENT_BINARY_DIR}/${scenario}/out
                   --chromium "${RSOI_CHROMIUM}"
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(LiveView.${scenario} PROPERTIES ENVIRONMENT "RSOI_NODE_MODULES=${RSOI_NODE_MODULES}"
                       TIMEOUT 180 RUN_SERIAL TRUE)
endforeach()
