# Record the palpation demo, replay it through mcap_player: identical estimates, metrics and PNGs.
add_executable(rsoi_replay_test replay_test.cpp)
target_link_libraries(rsoi_replay_test PRIVATE rsoi::mcap nlohmann_json::nlohmann_json rsoi_build_flags GTest::gtest_main)
target_compile_definitions(rsoi_replay_test PRIVATE RSOI_BINARY="$<TARGET_FILE:rsoi>" RSOI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(rsoi_replay_test rsoi mcap_player sim_arm position_position scripted tissue_phantom force_sensor
                 stereo_camera_sim tool_registration rls_hunt_crossley stiffness_map image_writer lump_evaluation)
gtest_discover_tests(rsoi_replay_test DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 900)
