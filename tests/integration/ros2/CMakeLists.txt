# RSOI's ROS 2 endpoints against the simulated dVRK peer (tests/peers), through the rsoi binary,
# on loopback-pinned Cyclone DDS, each test on its own domain.
add_executable(rsoi_ros2_integration_test ros2_test.cpp)
target_include_directories(rsoi_ros2_integration_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(rsoi_ros2_integration_test PRIVATE nlohmann_json::nlohmann_json rsoi_build_flags GTest::gtest_main)
target_compile_definitions(rsoi_ros2_integration_test PRIVATE RSOI_BINARY="$<TARGET_FILE:rsoi>"
                           CRTK_PEER="$<TARGET_FILE:crtk_psm_peer>")
add_dependencies(rsoi_ros2_integration_test rsoi crtk_psm_peer crtk_arm sim_arm signal_source position_position)
gtest_discover_tests(rsoi_ros2_integration_test DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/tests/support/cyclonedds_loopback.xml"
                                TIMEOUT 120)

# The palpation demo against the simulated dVRK, shortened (palpation_dvrk_short.json: ~30 s of
# real clock each). RUN_SERIAL: ctest runs nothing beside it, so the 1 kHz loop is not starved by
# the rest of the suite (what it judges does not depend on the loop's punctuality, but a loop
# starved for seconds palpates differently); PROCESSORS 2 says what it occupies.
add_executable(rsoi_palpation_dvrk_test palpation_dvrk_test.cpp)
target_include_directories(rsoi_palpation_dvrk_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(rsoi_palpation_dvrk_test PRIVATE nlohmann_json::nlohmann_json rsoi_build_flags GTest::gtest_main)
target_compile_definitions(rsoi_palpation_dvrk_test PRIVATE RSOI_BINARY="$<TARGET_FILE:rsoi>"
                           CRTK_PEER="$<TARGET_FILE:crtk_psm_peer>")
add_dependencies(rsoi_palpation_dvrk_test rsoi crtk_psm_peer crtk_arm sim_arm position_position scripted tissue_phantom
                 force_sensor stereo_camera_sim tool_registration rls_hunt_crossley stiffness_map image_writer
                 lump_evaluation csv_sink)
gtest_discover_tests(rsoi_palpation_dvrk_test DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/tests/support/cyclonedds_loopback.xml"
                                TIMEOUT 240 RUN_SERIAL TRUE PROCESSORS 2)
