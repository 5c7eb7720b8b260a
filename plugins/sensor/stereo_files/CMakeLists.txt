rsoi_add_plugin(stereo_files MANIFEST plugin.json SOURCES src/stereo_files.cpp LINK rsoi_stereo)
target_link_options(stereo_files PRIVATE ${RSOI_STEREO_PLUGIN_LINK_OPTIONS})
# The example_config's tiny pair (64 x 48, shifted by 8 px) as data files: share/rsoi/stereo_files/.
add_custom_command(TARGET stereo_files POST_BUILD
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/share/rsoi/stereo_files
                   COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/data/example_left.png
                           ${CMAKE_CURRENT_SOURCE_DIR}/data/example_right.png ${PROJECT_BINARY_DIR}/share/rsoi/stereo_files/)
install(FILES data/example_left.png data/example_right.png DESTINATION ${CMAKE_INSTALL_DATADIR}/rsoi/stereo_files)

rsoi_add_plugin_test(stereo_files test/stereo_files_test.cpp)
if(TARGET stereo_files_test)
  target_link_libraries(stereo_files_test PRIVATE rsoi_stereo)
  target_compile_definitions(stereo_files_test PRIVATE RSOI_OPENCV_DATA_DIR="${RSOI_OPENCV_DATA_DIR}"
                             RSOI_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  add_dependencies(stereo_files_test stereo_reconstruction)
endif()
