rsoi_add_plugin(stereo_reconstruction MANIFEST plugin.json SOURCES src/stereo_reconstruction.cpp LINK rsoi_stereo)
target_link_options(stereo_reconstruction PRIVATE ${RSOI_STEREO_PLUGIN_LINK_OPTIONS})

rsoi_add_plugin_test(stereo_reconstruction test/stereo_reconstruction_test.cpp test/phantom_measurement_test.cpp)
if(TARGET stereo_reconstruction_test)
  target_link_libraries(stereo_reconstruction_test PRIVATE rsoi_stereo)
  target_compile_definitions(stereo_reconstruction_test PRIVATE RSOI_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}"
                             RSOI_PHANTOM_DIR="${PROJECT_SOURCE_DIR}/manifests/phantoms")
  add_dependencies(stereo_reconstruction_test stereo_camera_sim)
endif()
