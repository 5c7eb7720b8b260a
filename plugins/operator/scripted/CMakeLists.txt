rsoi_add_plugin(scripted MANIFEST plugin.json SOURCES src/scripted.cpp src/script.cpp src/hand.cpp)
rsoi_add_plugin_test(scripted test/scripted_test.cpp)
if(TARGET scripted_test)
  # The testbed palpation (master, position_position, slave, tissue_phantom) of the fast-descent test.
  add_dependencies(scripted_test sim_arm mock_robot position_position tissue_phantom)
  # The refine test's stiffness map: scripted palpations (stiffness_map's test plugin) painted by it.
  add_dependencies(scripted_test stiffness_map stereo_camera_sim test_palpation_script)
  target_compile_definitions(scripted_test PRIVATE
                             RSOI_SCRIPT_PLUGIN_DIR="${PROJECT_BINARY_DIR}/plugins/overlay/stiffness_map/test_plugins")
  target_compile_definitions(scripted_test PRIVATE RSOI_PHANTOM_DIR="${PROJECT_SOURCE_DIR}/manifests/phantoms")
endif()
