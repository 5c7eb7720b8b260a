# mcap_player links the MCAP reader and the ROS 2 mapping: both depend on the SDK only, as a
# plugin may.
rsoi_add_plugin(mcap_player MANIFEST plugin.json SOURCES src/mcap_player.cpp LINK rsoi::mcap rsoi::ros2)
rsoi_add_plugin_test(mcap_player test/mcap_player_test.cpp)
if(TARGET mcap_player_test)
  target_link_libraries(mcap_player_test PRIVATE rsoi::mcap rsoi::ros2)
endif()
# The example_config's recording (hello.json's first 50 ms, made by rsoi run --record): share/rsoi/mcap_player/.
add_custom_command(TARGET mcap_player POST_BUILD
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/share/rsoi/mcap_player
                   COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/data/example.mcap
                           ${PROJECT_BINARY_DIR}/share/rsoi/mcap_player/)
install(FILES data/example.mcap DESTINATION ${CMAKE_INSTALL_DATADIR}/rsoi/mcap_player)
