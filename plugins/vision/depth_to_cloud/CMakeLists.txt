rsoi_add_plugin(depth_to_cloud MANIFEST plugin.json SOURCES src/depth_to_cloud.cpp)
