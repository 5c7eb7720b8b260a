rsoi_add_plugin(wrench_select MANIFEST plugin.json SOURCES src/wrench_select.cpp)
rsoi_add_plugin_test(wrench_select test/wrench_select_test.cpp)
