find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
rsoi_add_plugin(tool_registration MANIFEST plugin.json SOURCES src/tool_registration.cpp src/tool_detector.cpp
                LINK rsoi_registration opencv_core opencv_imgproc)
target_include_directories(tool_registration SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
rsoi_add_plugin_test(tool_registration test/tool_registration_test.cpp src/tool_detector.cpp)
if(TARGET tool_registration_test)
  target_include_directories(tool_registration_test PRIVATE src)
  target_include_directories(tool_registration_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(tool_registration_test PRIVATE rsoi_registration opencv_core opencv_imgproc)
  target_link_libraries(tool_registration_test PRIVATE nlohmann_json::nlohmann_json)
  # The scripted tool path and contacts come from the overlay's test-only source plugin.
  target_compile_definitions(tool_registration_test PRIVATE
                             RSOI_SCRIPT_PLUGIN_DIR="${PROJECT_BINARY_DIR}/plugins/overlay/stiffness_map/test_plugins")
  add_dependencies(tool_registration_test stereo_camera_sim test_palpation_script)
endif()
