# manifests/palpation.json as users run it: the lump found (TPR, PPV, centroid error), identical
# reruns, and the moved-lump check; the PNGs are copied into this build directory.
add_executable(rsoi_palpation_test palpation_test.cpp)
target_link_libraries(rsoi_palpation_test PRIVATE nlohmann_json::nlohmann_json rsoi_build_flags GTest::gtest_main)
target_compile_definitions(rsoi_palpation_test PRIVATE RSOI_BINARY="$<TARGET_FILE:rsoi>"
                           RSOI_FIGURE_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(rsoi_palpation_test rsoi sim_arm position_position scripted tissue_phantom force_sensor stereo_camera_sim
                 tool_registration rls_hunt_crossley stiffness_map image_writer lump_evaluation)
gtest_discover_tests(rsoi_palpation_test DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 900)
