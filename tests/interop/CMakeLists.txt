# The ROS 2 mapping (libraries/ros2) checked against code RSOI did not write: every mapped part's CDR
# decoded and re-encoded by Foxglove's @foxglove/rosmsg2-serialization (node/ros2_cdr.mjs), with
# RSOI's .msg schemas and with the official definitions of @foxglove/rosmsg-msgs-common.
find_program(RSOI_NODE_EXECUTABLE node REQUIRED)
# scripts/setup installs the packages into build/node of the source tree (one copy for every build directory).
set(RSOI_NODE_MODULES ${PROJECT_SOURCE_DIR}/build/node/node_modules CACHE PATH "node_modules of tests/interop/node")
add_executable(rsoi_ros2_interop_test ros2_cdr_test.cpp)
target_link_libraries(rsoi_ros2_interop_test PRIVATE rsoi::ros2 nlohmann_json::nlohmann_json rsoi_build_flags
                      GTest::gtest_main)
target_compile_definitions(rsoi_ros2_interop_test PRIVATE RSOI_NODE="${RSOI_NODE_EXECUTABLE}"
                           RSOI_NODE_MODULES="${RSOI_NODE_MODULES}" RSOI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(rsoi_ros2_interop_test DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES TIMEOUT 300)
