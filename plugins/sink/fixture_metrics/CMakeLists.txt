find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

rsoi_add_plugin(fixture_metrics MANIFEST plugin.json SOURCES src/fixture_metrics.cpp
                LINK rsoi_phantom nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(fixture_metrics SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(fixture_metrics rsoi_data)

# The tests run the forbidden-region chain (camera ground-truth depth -> depth_to_cloud ->
# forbidden_region, point_cloud_frvf) into fixture_metrics and read metrics.json back.
rsoi_add_plugin_test(fixture_metrics test/fixture_metrics_test.cpp)
if(TARGET fixture_metrics_test)
  target_link_libraries(fixture_metrics_test PRIVATE rsoi_phantom rsoi_camera_sim nlohmann_json::nlohmann_json)
  target_compile_definitions(fixture_metrics_test PRIVATE RSOI_PHANTOM_DIR="${PROJECT_SOURCE_DIR}/manifests/phantoms")
  add_dependencies(fixture_metrics_test stereo_camera_sim depth_to_cloud forbidden_region point_cloud_frvf mock_robot)
endif()
