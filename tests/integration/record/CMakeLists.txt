# `rsoi run --record` and `rsoi bag info`, checked by the npm MCAP and ROS 2 readers (tests/interop/node,
# installed into ${PROJECT_BINARY_DIR}/node by scripts/setup).
find_program(RSOI_NODE_EXECUTABLE node REQUIRED)
# scripts/setup installs the packages into build/node of the source tree (one copy for every build directory).
set(RSOI_NODE_MODULES ${PROJECT_SOURCE_DIR}/build/node/node_modules CACHE PATH "node_modules of tests/interop/node")
add_executable(rsoi_record_test record_test.cpp)
target_link_libraries(rsoi_record_test PRIVATE rsoi::mcap rsoi::ros2 nlohmann_json::nlohmann_json rsoi_build_flags
                      GTest::gtest_main)
target_compile_definitions(rsoi_record_test PRIVATE RSOI_BINARY="$<TARGET_FILE:rsoi>" RSOI_NODE="${RSOI_NODE_EXECUTABLE}"
                           RSOI_NODE_MODULES="${RSOI_NODE_MODULES}" RSOI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(rsoi_record_test rsoi signal_source csv_sink sim_arm position_position scripted tissue_phantom force_sensor
                 stereo_camera_sim tool_registration rls_hunt_crossley stiffness_map image_writer lump_evaluation)
gtest_discover_tests(rsoi_record_test DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 600)
