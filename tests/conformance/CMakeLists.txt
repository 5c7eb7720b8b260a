# Every plugin through the conformance suite, and the broken test plugins failing it.
add_executable(rsoi_conformance_test conformance_test.cpp)
target_link_libraries(rsoi_conformance_test PRIVATE rsoi::conformance rsoi_build_flags GTest::gtest_main)
target_compile_definitions(rsoi_conformance_test PRIVATE RSOI_PLUGIN_DIR="${RSOI_PLUGIN_OUTPUT_DIR}"
                           RSOI_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/test_plugins")
add_dependencies(rsoi_conformance_test rsoi_test_plugins rsoi_data signal_source csv_sink mock_robot mock_sensor
                 tissue_phantom force_sensor stereo_camera_sim sim_arm scripted position_position)
gtest_discover_tests(rsoi_conformance_test DISCOVERY_MODE PRE_TEST)
add_dependencies(rsoi_conformance_test rls_hunt_crossley rls_kelvin_voigt adaptive_identification multi_estimator)
add_dependencies(rsoi_conformance_test crtk_arm wrench_sum depth_to_cloud forbidden_region point_cloud_frvf fixture_metrics)
add_dependencies(rsoi_conformance_test transparent_3ch model_based wrench_select)
add_dependencies(rsoi_conformance_test openigtlink)  # bridge/openigtlink (libopenigtlink-dev)
