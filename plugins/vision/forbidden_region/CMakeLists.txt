find_package(OpenCV REQUIRED COMPONENTS core imgproc)

rsoi_add_plugin(forbidden_region MANIFEST plugin.json SOURCES src/forbidden_region.cpp src/region.cpp
                LINK ${OpenCV_LIBS})
target_include_directories(forbidden_region SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

rsoi_add_plugin_test(forbidden_region test/forbidden_region_test.cpp src/region.cpp)
if(TARGET forbidden_region_test)
  target_include_directories(forbidden_region_test PRIVATE src)
  target_include_directories(forbidden_region_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(forbidden_region_test PRIVATE rsoi_phantom rsoi_camera_sim ${OpenCV_LIBS})
  target_compile_definitions(forbidden_region_test PRIVATE RSOI_PHANTOM_DIR="${PROJECT_SOURCE_DIR}/manifests/phantoms")
  add_dependencies(forbidden_region_test stereo_camera_sim depth_to_cloud)
endif()
