rsoi_add_plugin(wrench_sum MANIFEST plugin.json SOURCES src/wrench_sum.cpp)
rsoi_add_plugin_test(wrench_sum test/wrench_sum_test.cpp)
