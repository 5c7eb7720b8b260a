rsoi_add_plugin(rls_hunt_crossley MANIFEST plugin.json SOURCES src/rls_hunt_crossley.cpp LINK rsoi_estimation)
rsoi_add_plugin_test(rls_hunt_crossley test/rls_hunt_crossley_test.cpp test/testbed_palpation_test.cpp)
if(TARGET rls_hunt_crossley_test)
  # The testbed palpation (test/testbed_palpation_test.cpp) runs the simulated testbed and plots
  # the estimates with OpenCV into the build tree.
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  add_dependencies(rls_hunt_crossley_test test_palpation_player scripted sim_arm position_position tissue_phantom
                   force_sensor)
  target_include_directories(rls_hunt_crossley_test PRIVATE ${PROJECT_SOURCE_DIR}/libraries/estimation/test)
  target_include_directories(rls_hunt_crossley_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(rls_hunt_crossley_test PRIVATE opencv_core opencv_imgproc opencv_imgcodecs rsoi_phantom)
  target_compile_definitions(rls_hunt_crossley_test PRIVATE RSOI_PHANTOM_DIR="${PROJECT_SOURCE_DIR}/manifests/phantoms"
                             RSOI_FIGURE_DIR="${CMAKE_CURRENT_BINARY_DIR}")
endif()
