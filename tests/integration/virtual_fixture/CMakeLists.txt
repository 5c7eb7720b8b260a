# manifests/virtual_fixture.json as users run it, in both modes: the fixture keeps the slave above
# the wall, teleoperation alone does not; reruns are byte-identical; Fig. 4.15 written here.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(rsoi_virtual_fixture_test virtual_fixture_test.cpp)
target_link_libraries(rsoi_virtual_fixture_test PRIVATE nlohmann_json::nlohmann_json opencv_core opencv_imgproc
                      opencv_imgcodecs rsoi_build_flags GTest::gtest_main)
target_include_directories(rsoi_virtual_fixture_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(rsoi_virtual_fixture_test PRIVATE RSOI_BINARY="$<TARGET_FILE:rsoi>"
                           RSOI_FIGURE_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(rsoi_virtual_fixture_test rsoi sim_arm position_position scripted tissue_phantom force_sensor
                 csv_sink stereo_camera_sim stereo_reconstruction forbidden_region point_cloud_frvf wrench_sum fixture_metrics)
gtest_discover_tests(rsoi_virtual_fixture_test DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 900)
