rsoi_add_plugin(point_cloud_frvf MANIFEST plugin.json SOURCES src/point_cloud_frvf.cpp LINK rsoi_frvf)
# The plugin must unload (conformance): no STB_GNU_UNIQUE symbols (libstdc++'s inline statics),
# and the PCL template instantiations in rsoi_frvf not exported — else the PCL libraries bind to
# them and keep this library mapped as long as they stay loaded.
target_compile_options(point_cloud_frvf PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique>)
target_link_options(point_cloud_frvf PRIVATE -Wl,--exclude-libs,ALL)

# The tests drive the chain camera -> depth_to_cloud -> forbidden_region -> point_cloud_frvf.
rsoi_add_plugin_test(point_cloud_frvf test/point_cloud_frvf_test.cpp)
if(TARGET point_cloud_frvf_test)
  target_link_libraries(point_cloud_frvf_test PRIVATE rsoi_frvf rsoi_phantom rsoi_camera_sim)
  target_compile_definitions(point_cloud_frvf_test PRIVATE RSOI_PHANTOM_DIR="${PROJECT_SOURCE_DIR}/manifests/phantoms")
  add_dependencies(point_cloud_frvf_test stereo_camera_sim depth_to_cloud forbidden_region mock_robot)
endif()
