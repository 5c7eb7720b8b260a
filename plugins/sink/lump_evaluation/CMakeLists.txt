find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
rsoi_add_plugin(lump_evaluation MANIFEST plugin.json SOURCES src/lump_evaluation.cpp src/palpation_scores.cpp
                LINK rsoi_phantom opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(lump_evaluation SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(lump_evaluation rsoi_data)
rsoi_add_plugin_test(lump_evaluation test/lump_evaluation_test.cpp)
if(TARGET lump_evaluation_test)
  target_link_libraries(lump_evaluation_test PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(lump_evaluation_test PRIVATE RSOI_PHANTOM_DIR="${PROJECT_SOURCE_DIR}/manifests/phantoms")
  target_link_libraries(lump_evaluation_test PRIVATE rsoi_phantom opencv_core opencv_imgproc opencv_imgcodecs)
  # PalpationScores is tested directly too (its scoring against the tissue under the tool).
  target_sources(lump_evaluation_test PRIVATE src/palpation_scores.cpp)
  target_include_directories(lump_evaluation_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(lump_evaluation_test PRIVATE
                             RSOI_SCRIPT_PLUGIN_DIR="${PROJECT_BINARY_DIR}/plugins/overlay/stiffness_map/test_plugins")
  add_dependencies(lump_evaluation_test stiffness_map stereo_camera_sim test_palpation_script)
endif()
