# Plugins that exist to test the runtime: faults, stale inputs, ABI and port mismatches, modes.
set(RSOI_TEST_PLUGIN_DIR ${PROJECT_BINARY_DIR}/test_plugins)
add_custom_target(rsoi_test_plugins)
foreach(p relay follower thrower any_sink mode_commander)
  rsoi_add_plugin(test_${p} MANIFEST ${p}/plugin.json SOURCES ${p}/${p}.cpp OUTPUT_DIRECTORY ${RSOI_TEST_PLUGIN_DIR}
                  NO_INSTALL)
  add_dependencies(rsoi_test_plugins test_${p})
endforeach()

# test_relay's code under two other names, each with one defect the loader must refuse.
rsoi_add_plugin(test_bad_abi MANIFEST bad_abi/plugin.json SOURCES relay/relay.cpp
                OUTPUT_DIRECTORY ${RSOI_TEST_PLUGIN_DIR} NO_INSTALL)
target_compile_definitions(test_bad_abi PRIVATE RSOI_PLUGIN_ABI_VERSION=99 TEST_RELAY_NAME="test_bad_abi")
rsoi_add_plugin(test_port_mismatch MANIFEST port_mismatch/plugin.json SOURCES relay/relay.cpp
                OUTPUT_DIRECTORY ${RSOI_TEST_PLUGIN_DIR} NO_INSTALL)
target_compile_definitions(test_port_mismatch PRIVATE TEST_RELAY_NAME="test_port_mismatch")
add_dependencies(rsoi_test_plugins test_bad_abi test_port_mismatch)

# Plugins that must fail conformance, each for one reason (tests/conformance checks the messages).
foreach(p allocating global_state nan_on_stale drifting_robot nan_parameter nan_point nan_effort)
  rsoi_add_plugin(test_${p} MANIFEST broken/${p}/plugin.json SOURCES broken/${p}/${p}.cpp
                  OUTPUT_DIRECTORY ${RSOI_TEST_PLUGIN_DIR} NO_INSTALL)
  add_dependencies(rsoi_test_plugins test_${p})
endforeach()
