# Plugin READMEs against plugin.json: each README's port table is generated from plugin.json by
# rsoi_port_tables --write and checked by --check (every port's direction, type, units and doc).
add_executable(rsoi_port_tables port_tables.cpp)
target_link_libraries(rsoi_port_tables PRIVATE nlohmann_json::nlohmann_json rsoi_build_flags)

add_test(NAME PortTables.EveryPluginReadmeAgreesWithItsPluginJson
         COMMAND rsoi_port_tables --check ${PROJECT_SOURCE_DIR}/plugins)
# A plugin whose README says other units and leaves a port out: the check names both.
add_test(NAME PortTables.NamesThePluginPortAndFieldThatDisagree
         COMMAND rsoi_port_tables --check ${CMAKE_CURRENT_SOURCE_DIR}/fixture/plugins)
set_tests_properties(
  PortTables.NamesThePluginPortAndFieldThatDisagree
  PROPERTIES
    PASS_REGULAR_EXPRESSION
    "plugins/sensor/example/README.md: port `depth`: units: the README says \"mm\", plugin.json says \"m\"\nplugins/sensor/example/README.md: port `info` is in plugin.json but not in the README's port table\n2 disagreement")
