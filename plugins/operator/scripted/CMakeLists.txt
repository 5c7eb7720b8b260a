rsoi_add_plugin(scripted MANIFEST plugin.json SOURCES src/scripted.cpp src/script.cpp src/hand.cpp)
rsoi_add_plugin_test(scripted test/scripted_test.cpp)
if(TARGET scripted_test)
  # The testbed palpation (master, position_position, slave, tissue_phantom) of the fast-descent test.
  add_dependencies(scripted_test sim_arm mock_robot position_position tissue_phantom)
  target_compile_definitions(scripted_test PRIVATE RSOI_PHANTOM_DIR="${PROJECT_SOURCE_DIR}/manifests/phantoms")
endif()
