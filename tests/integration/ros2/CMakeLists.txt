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
