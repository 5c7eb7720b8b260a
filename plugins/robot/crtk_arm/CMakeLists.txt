rsoi_add_plugin(crtk_arm MANIFEST plugin.json SOURCES src/crtk_arm.cpp)
rsoi_add_plugin_test(crtk_arm test/crtk_arm_test.cpp)
