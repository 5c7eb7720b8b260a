# bridge/openigtlink links Debian's libOpenIGTLink 1.11 (libopenigtlink-dev), found through its
# OpenIGTLinkConfig.cmake; its tests run the reference example programs, compiled here from the
# sources Debian's openigtlink-examples package installs (never copied into the tree).
find_package(OpenIGTLink REQUIRED NO_MODULE)
find_library(RSOI_OPENIGTLINK_LIBRARY NAMES OpenIGTLink HINTS ${OpenIGTLink_LIBRARY_DIRS} REQUIRED)
if(NOT TARGET rsoi_openigtlink)
  add_library(rsoi_openigtlink INTERFACE IMPORTED GLOBAL)
  target_include_directories(rsoi_openigtlink SYSTEM INTERFACE ${OpenIGTLink_INCLUDE_DIRS})
  target_link_libraries(rsoi_openigtlink INTERFACE ${RSOI_OPENIGTLINK_LIBRARY} Threads::Threads)
endif()

rsoi_add_plugin(openigtlink MANIFEST plugin.json
                SOURCES src/openigtlink_bridge.cpp src/config.cpp src/network.cpp src/network_io.cpp src/wire.cpp
                LINK rsoi_openigtlink)

# The reference examples, built from /usr/share/doc/openigtlink-examples/examples (the package's
# own CMakeLists use directory-scoped include/link settings, so each program is added here).
set(RSOI_OPENIGTLINK_EXAMPLES_DIR /usr/share/doc/openigtlink-examples/examples
    CACHE PATH "Sources of Debian's openigtlink-examples package")
set(igtl_examples Receiver/ReceiveClient Tracker/TrackerClient Tracker/TrackerServer PolyData/PolyDataClient
                  String/StringClient)
set(RSOI_IGTL_EXAMPLE_BIN ${CMAKE_CURRENT_BINARY_DIR}/examples)
foreach(example ${igtl_examples})
  get_filename_component(name ${example} NAME)
  if(NOT EXISTS ${RSOI_OPENIGTLINK_EXAMPLES_DIR}/${example}.cxx)
    message(FATAL_ERROR "${RSOI_OPENIGTLINK_EXAMPLES_DIR}/${example}.cxx not found: install openigtlink-examples "
                        "(scripts/setup does)")
  endif()
  add_executable(igtl_${name} ${RSOI_OPENIGTLINK_EXAMPLES_DIR}/${example}.cxx)
  target_link_libraries(igtl_${name} PRIVATE rsoi_openigtlink)
  target_compile_options(igtl_${name} PRIVATE -w)  # third-party example code, built as shipped
  set_target_properties(igtl_${name} PROPERTIES OUTPUT_NAME ${name} RUNTIME_OUTPUT_DIRECTORY ${RSOI_IGTL_EXAMPLE_BIN})
  list(APPEND igtl_example_targets igtl_${name})
endforeach()
add_custom_target(openigtlink_examples DEPENDS ${igtl_example_targets})

if(RSOI_BUILD_TESTS)
  # A test-only source of known values of every type the bridge sends (not installed).
  rsoi_add_plugin(test_igtl_scene MANIFEST test/igtl_scene/plugin.json SOURCES test/igtl_scene/igtl_scene.cpp
                  OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/test_plugins NO_INSTALL)
endif()
rsoi_add_plugin_test(openigtlink test/openigtlink_bridge_test.cpp test/malformed_input_test.cpp
                     test/palpation_slicer_test.cpp test/peer.cpp)
if(TARGET openigtlink_test)
  target_link_libraries(openigtlink_test PRIVATE rsoi_openigtlink)
  target_compile_definitions(openigtlink_test PRIVATE RSOI_IGTL_EXAMPLES="${RSOI_IGTL_EXAMPLE_BIN}"
                             RSOI_SCENE_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/test_plugins"
                             RSOI_MANIFEST_DIR="${PROJECT_SOURCE_DIR}/manifests")
  # The palpation_slicer test runs the whole palpation demo's plugins.
  add_dependencies(openigtlink_test openigtlink_examples test_igtl_scene sim_arm position_position scripted
                   tissue_phantom force_sensor stereo_camera_sim tool_registration rls_hunt_crossley stiffness_map
                   image_writer lump_evaluation)
endif()
