# manifests/palpation_trials.json through rsoi, cut and fitted by rsoi-tissue-validate: the
# dissertation's model-validation finding (2.3) reproduced on the simulated phantom, with a PNG
# figure and the side-by-side comparison written here in the build tree.
add_executable(rsoi_palpation_trials_test palpation_trials_test.cpp)
target_link_libraries(rsoi_palpation_trials_test PRIVATE rsoi_tissue_models opencv_core opencv_imgproc opencv_imgcodecs
                      rsoi_build_flags GTest::gtest_main)
target_include_directories(rsoi_palpation_trials_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(rsoi_palpation_trials_test PRIVATE RSOI_BINARY="$<TARGET_FILE:rsoi>"
                           RSOI_TISSUE_VALIDATE="$<TARGET_FILE:rsoi-tissue-validate>"
                           RSOI_FIGURE_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(rsoi_palpation_trials_test rsoi rsoi-tissue-validate sim_arm position_position scripted tissue_phantom
                 force_sensor csv_sink)
gtest_discover_tests(rsoi_palpation_trials_test DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 600)
