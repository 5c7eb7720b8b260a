find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
rsoi_add_plugin(image_writer MANIFEST plugin.json SOURCES src/image_writer.cpp
                LINK opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
target_include_directories(image_writer SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
rsoi_add_plugin_test(image_writer test/image_writer_test.cpp)
if(TARGET image_writer_test)
  target_include_directories(image_writer_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(image_writer_test PRIVATE opencv_core opencv_imgcodecs opencv_videoio)
  target_compile_definitions(image_writer_test PRIVATE
                             RSOI_SCRIPT_PLUGIN_DIR="${PROJECT_BINARY_DIR}/plugins/overlay/stiffness_map/test_plugins")
  add_dependencies(image_writer_test stereo_camera_sim stiffness_map test_palpation_script)
endif()
