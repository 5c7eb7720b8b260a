# The Cyclone DDS transport: the wire types (idl/*.idl, compiled by idlc at build time), their
# converters, and the writers/readers behind framework/transport/transport.hpp. The only target
# that includes DDS headers.
find_package(CycloneDDS REQUIRED)

set(rsoi_dds_idl
  idl/Header.idl idl/Vector3.idl idl/Pose.idl idl/Twist.idl idl/Wrench.idl idl/Transform.idl
  idl/JointState.idl idl/OperatingState.idl idl/StateCommand.idl idl/ContactEvent.idl
  idl/TissueEstimate.idl idl/Image.idl idl/StereoImage.idl idl/CameraInfo.idl idl/PointCloud.idl
  idl/Polygon2D.idl idl/ModeCommand.idl idl/ModeAck.idl)
idlc_generate(TARGET rsoi_dds_idl FILES ${rsoi_dds_idl} INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/idl
              WARNINGS no-implicit-extensibility)
# The generated C, compiled once and without the project's C++ warning flags.
add_library(rsoi_dds_wire OBJECT)
target_link_libraries(rsoi_dds_wire PRIVATE rsoi_dds_idl CycloneDDS::ddsc)
set_target_properties(rsoi_dds_wire PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(rsoi_transport_dds STATIC wire_types.cpp dds_transport.cpp $<TARGET_OBJECTS:rsoi_dds_wire>)
target_include_directories(rsoi_transport_dds PUBLIC ${PROJECT_SOURCE_DIR}/framework
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(rsoi_transport_dds rsoi_dds_idl_generate)
target_link_libraries(rsoi_transport_dds PUBLIC rsoi_manifest rsoi::sdk CycloneDDS::ddsc
                      PRIVATE spdlog::spdlog fmt::fmt rsoi_build_flags)

if(RSOI_BUILD_TESTS)
  add_executable(rsoi_dds_test test/wire_types_test.cpp test/dds_transport_test.cpp)
  target_link_libraries(rsoi_dds_test PRIVATE rsoi_transport_dds rsoi_build_flags GTest::gtest_main)
  target_include_directories(rsoi_dds_test PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
  gtest_discover_tests(rsoi_dds_test DISCOVERY_MODE PRE_TEST
                       PROPERTIES ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/tests/support/cyclonedds_loopback.xml")
endif()
