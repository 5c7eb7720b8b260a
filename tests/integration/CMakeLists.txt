# Whole-manifest tests through the rsoi binary, run from the source tree.
add_executable(rsoi_cli_test cli_test.cpp)
target_link_libraries(rsoi_cli_test PRIVATE nlohmann_json::nlohmann_json rsoi_build_flags GTest::gtest_main)
target_compile_definitions(rsoi_cli_test PRIVATE RSOI_BINARY="$<TARGET_FILE:rsoi>"
                           RSOI_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/test_plugins")
add_dependencies(rsoi_cli_test rsoi rsoi_test_plugins signal_source csv_sink)
gtest_discover_tests(rsoi_cli_test DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# The simulated testbed's whole-manifest tests.
add_subdirectory(teleoperation)
add_subdirectory(teleoperation_model_based)  # Controllers I and II beside position_position (Ch. 3)
add_subdirectory(multiprocess)
add_subdirectory(security)  # DDS Security: rsoi security init, secured runs, refused participants

# Palpation trials and the offline tissue-model validation (rsoi-tissue-validate).
add_subdirectory(palpation_trials)
add_subdirectory(virtual_fixture)
add_subdirectory(palpation)
add_subdirectory(record)
add_subdirectory(replay)
add_subdirectory(ros2)
add_subdirectory(live_view)  # rsoi run --serve: Foxglove WebSocket and the page
