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
add_subdirectory(source/mcap_player)  # plays MCAP recordings onto ports (links rsoi::mcap, rsoi::ros2)
add_subdirectory(sink/csv_sink)
add_subdirectory(robot/crtk_arm)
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
add_subdirectory(estimator/rls_kelvin_voigt)
add_subdirectory(estimator/adaptive_identification)
add_subdirectory(estimator/multi_estimator)
# Forbidden-region virtual fixtures.
add_subdirectory(controller/wrench_sum)
add_subdirectory(vision/depth_to_cloud)
add_subdirectory(vision/forbidden_region)
add_subdirectory(virtual_fixture/point_cloud_frvf)
add_subdirectory(sink/fixture_metrics)

# Stereo reconstruction (issue 8).
add_subdirectory(vision/stereo_reconstruction)
add_subdirectory(sensor/stereo_files)
# Palpation with the stiffness overlay (registration, overlay, image output, lump evaluation).
add_subdirectory(vision/tool_registration)
add_subdirectory(overlay/stiffness_map)
add_subdirectory(sink/image_writer)
add_subdirectory(sink/cloud_writer)  # point clouds to PCD / PLY (PCL io)
# OpenIGTLink bridge to 3D Slicer (issue 17; libopenigtlink-dev).
add_subdirectory(bridge/openigtlink)
add_subdirectory(sink/lump_evaluation)
# Teleoperation with an estimated environment model (Yamamoto 2011 Ch. 3; libraries/teleoperation).
add_subdirectory(controller/transparent_3ch)
add_subdirectory(controller/model_based)
add_subdirectory(controller/wrench_select)  # one arm input, controllers that change with the mode

# rsoi_programs: what a user runs, without the tests: the rsoi binary, every plugin above, the
# tools and the data (scripts/demo builds only this; scripts/test builds the rest).
function(rsoi_plugin_targets dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  set(found "")
  foreach(t IN LISTS targets)
    get_target_property(name ${t} RSOI_PLUGIN_NAME)
    if(name)
      list(APPEND found ${t})
    endif()
  endforeach()
  foreach(d IN LISTS subdirs)
    rsoi_plugin_targets(${d} more)
    list(APPEND found ${more})
  endforeach()
  set(${out} ${found} PARENT_SCOPE)
endfunction()
rsoi_plugin_targets(${CMAKE_CURRENT_SOURCE_DIR} rsoi_plugins)
add_custom_target(rsoi_programs)
add_dependencies(rsoi_programs rsoi rsoi-tissue-validate rsoi-stereo-calibrate rsoi-teleop-analysis rsoi_data ${rsoi_plugins})
