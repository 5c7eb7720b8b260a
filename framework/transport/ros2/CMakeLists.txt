# ROS 2 endpoints: ports on ROS 2 topics over Cyclone DDS, with the CDR of the one ROS 2 mapping
# (libraries/ros2) carried by a raw-CDR sertype, as rmw_cyclonedds does. The IDL of the ROS 2
# side (libraries/ros2/idl) is for the programs on the other end; this target needs none of it.
find_package(CycloneDDS REQUIRED)

add_library(rsoi_transport_ros2 STATIC raw_cdr.cpp ros2_transport.cpp topic_tools.cpp)
target_include_directories(rsoi_transport_ros2 PUBLIC ${PROJECT_SOURCE_DIR}/framework)
target_link_libraries(rsoi_transport_ros2 PUBLIC rsoi_manifest rsoi::sdk rsoi_dds_security PRIVATE rsoi::ros2 CycloneDDS::ddsc
                      spdlog::spdlog fmt::fmt rsoi_build_flags)

if(RSOI_BUILD_TESTS)
  add_executable(rsoi_ros2_transport_test test/ros2_transport_test.cpp ../test/malloc_probe.cpp)
  target_link_libraries(rsoi_ros2_transport_test PRIVATE rsoi_transport_ros2 CycloneDDS::ddsc rsoi_build_flags
                        GTest::gtest_main)
  target_include_directories(rsoi_ros2_transport_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../test)
  gtest_discover_tests(rsoi_ros2_transport_test DISCOVERY_MODE PRE_TEST
                       PROPERTIES ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/tests/support/cyclonedds_loopback.xml")
endif()
