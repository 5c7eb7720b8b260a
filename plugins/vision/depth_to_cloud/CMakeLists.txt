rsoi_add_plugin(depth_to_cloud MANIFEST plugin.json SOURCES src/depth_to_cloud.cpp)

rsoi_add_plugin_test(depth_to_cloud test/depth_to_cloud_test.cpp)
if(TARGET depth_to_cloud_test)
  target_link_libraries(depth_to_cloud_test PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(depth_to_cloud_test PRIVATE RSOI_PHANTOM_DIR="${PROJECT_SOURCE_DIR}/manifests/phantoms")
  add_dependencies(depth_to_cloud_test stereo_camera_sim)
endif()
