rsoi_add_plugin(stiffness_map MANIFEST plugin.json SOURCES src/stiffness_map_overlay.cpp LINK rsoi_stiffness_map)

if(RSOI_BUILD_TESTS)
  # A test-only source of scripted TissueEstimates and fixed transforms (not installed).
  rsoi_add_plugin(test_palpation_script MANIFEST test/palpation_script/plugin.json
                  SOURCES test/palpation_script/palpation_script.cpp
                  OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/test_plugins NO_INSTALL)
endif()
# calibrated_pair_test: opencv-doc's chessboard pair with its rsoi-stereo-calibrate calibration
# (K != P) through stereo_files and the overlay (skips, saying so, without opencv-doc).
rsoi_add_plugin_test(stiffness_map test/stiffness_map_overlay_test.cpp test/calibrated_pair_test.cpp)
if(TARGET stiffness_map_test)
  target_link_libraries(stiffness_map_test PRIVATE rsoi_stiffness_map rsoi_stereo opencv_imgcodecs opencv_calib3d)
  target_compile_definitions(
    stiffness_map_test PRIVATE RSOI_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}"
                               RSOI_SCRIPT_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/test_plugins"
                               RSOI_OPENCV_DATA_DIR="${RSOI_OPENCV_DATA_DIR}"
                               RSOI_CALIBRATE_TOOL="$<TARGET_FILE:rsoi-stereo-calibrate>")
  add_dependencies(stiffness_map_test test_palpation_script stereo_camera_sim stereo_files rsoi-stereo-calibrate)
endif()
