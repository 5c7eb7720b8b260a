# manifests/teleoperation_model_based.json as users run it: the three modes (position_position,
# Controller I, Controller II) palpate the same phantom; force and position tracking and the
# rendered stiffness of each, and a PNG figure written here in the build tree.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(rsoi_teleoperation_model_based_test teleoperation_model_based_test.cpp
                                                   ${CMAKE_CURRENT_SOURCE_DIR}/../teleoperation/csv_table.cpp)
target_include_directories(rsoi_teleoperation_model_based_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../teleoperation)
target_include_directories(rsoi_teleoperation_model_based_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rsoi_teleoperation_model_based_test PRIVATE nlohmann_json::nlohmann_json opencv_core
                      opencv_imgproc opencv_imgcodecs rsoi_build_flags GTest::gtest_main)
target_compile_definitions(rsoi_teleoperation_model_based_test PRIVATE RSOI_BINARY="$<TARGET_FILE:rsoi>"
                           RSOI_FIGURE_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(rsoi_teleoperation_model_based_test rsoi sim_arm position_position transparent_3ch model_based
                 wrench_select scripted tissue_phantom force_sensor rls_kelvin_voigt csv_sink)
gtest_discover_tests(rsoi_teleoperation_model_based_test DISCOVERY_MODE PRE_TEST
                     WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTIES TIMEOUT 600)
