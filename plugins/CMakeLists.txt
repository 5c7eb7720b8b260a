# In-tree plugins, each built exactly as a third party would: rsoi_add_plugin + rsoi::sdk only.
# Their tests (test/) run whole deployments through the runtime's test harness.

# rsoi_add_plugin_test(<plugin target> <sources>...): a GoogleTest binary for one plugin.
function(rsoi_add_plugin_test plugin)
  if(NOT RSOI_BUILD_TESTS)
    return()
  endif()
  add_executable(${plugin}_test ${ARGN})
  target_link_libraries(${plugin}_test PRIVATE rsoi_test_harness rsoi_build_flags GTest::gtest_main)
  target_compile_definitions(${plugin}_test PRIVATE RSOI_PLUGIN_DIR="${RSOI_PLUGIN_OUTPUT_DIR}"
                             RSOI_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/test_plugins")
  add_dependencies(${plugin}_test ${plugin} rsoi_test_plugins)
  gtest_discover_tests(${plugin}_test DISCOVERY_MODE PRE_TEST)
endfunction()

add_subdirectory(source/signal_source)
add_subdirectory(sink/csv_sink)
add_subdirectory(robot/mock_robot)
add_subdirectory(sensor/mock_sensor)

# The simulated testbed.
add_subdirectory(environment/tissue_phantom)
add_subdirectory(sensor/force_sensor)
add_subdirectory(sensor/stereo_camera_sim)
add_subdirectory(robot/sim_arm)
add_subdirectory(operator/scripted)
add_subdirectory(controller/position_position)

# Online tissue estimators (shared code in libraries/estimation).
add_subdirectory(estimator/rls_hunt_crossley)
# Palpation with the stiffness overlay (registration, overlay, image output, lump evaluation).
add_subdirectory(vision/tool_registration)
add_subdirectory(overlay/stiffness_map)
add_subdirectory(sink/image_writer)
add_subdirectory(sink/lump_evaluation)
add_subdirectory(estimator/rls_kelvin_voigt)
add_subdirectory(estimator/adaptive_identification)
add_subdirectory(estimator/multi_estimator)
