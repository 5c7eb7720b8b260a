# The Cyclone DDS transport: the wire types (idl/*.idl, compiled by idlc at build time), their
# converters, and the writers/readers behind framework/transport/transport.hpp. The only target
# that includes DDS headers.
find_package(CycloneDDS REQUIRED)

# Every idl/*.idl is a wire type (Header.idl is only nested): its converter is derived from the
# message's field list, so adding a type is its struct, its field list and its IDL file.
file(GLOB rsoi_dds_idl CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/idl/*.idl)
list(SORT rsoi_dds_idl)
set(rsoi_wire_includes "")
set(rsoi_wire_list "")
foreach(idl ${rsoi_dds_idl})
  get_filename_component(name ${idl} NAME_WE)
  string(APPEND rsoi_wire_includes "#include \"${name}.h\"\n")
  if(NOT name STREQUAL "Header")
    string(APPEND rsoi_wire_list "RSOI_WIRE_TYPE(${name})\n")
  endif()
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/wire_includes.inc CONTENT "${rsoi_wire_includes}")
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/wire_list.inc CONTENT "${rsoi_wire_list}")
# RSOI's Cyclone configuration, compiled in as a string (dds_transport.cpp).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cyclonedds_rsoi.xml)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/cyclonedds_rsoi.xml rsoi_cyclone_xml)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/cyclonedds_rsoi.inc
     CONTENT "R\"rsoi_xml(${rsoi_cyclone_xml})rsoi_xml\"\n" @ONLY)
idlc_generate(TARGET rsoi_dds_idl FILES ${rsoi_dds_idl} INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/idl
              WARNINGS no-implicit-extensibility)
# The generated C, compiled once and without the project's C++ warning flags.
add_library(rsoi_dds_wire OBJECT)
target_link_libraries(rsoi_dds_wire PRIVATE rsoi_dds_idl CycloneDDS::ddsc)
set_target_properties(rsoi_dds_wire PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The participant properties of DDS Security, shared with the ROS 2 endpoints' participant.
add_library(rsoi_dds_security STATIC security.cpp)
target_include_directories(rsoi_dds_security PUBLIC ${PROJECT_SOURCE_DIR}/framework)
target_link_libraries(rsoi_dds_security PRIVATE CycloneDDS::ddsc rsoi_build_flags)

add_library(rsoi_transport_dds STATIC wire_types.cpp wire_check.cpp dds_transport.cpp $<TARGET_OBJECTS:rsoi_dds_wire>)
target_include_directories(rsoi_transport_dds PUBLIC ${PROJECT_SOURCE_DIR}/framework
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(rsoi_transport_dds rsoi_dds_idl_generate)
target_link_libraries(rsoi_transport_dds PUBLIC rsoi_manifest rsoi::sdk CycloneDDS::ddsc rsoi_dds_security
                      PRIVATE spdlog::spdlog fmt::fmt rsoi_build_flags)

if(RSOI_BUILD_TESTS)
  # With the hand-off's own tests (framework/transport/test), which need no middleware.
  add_executable(rsoi_dds_test test/wire_types_test.cpp test/wire_check_test.cpp test/dds_transport_test.cpp ../test/handoff_test.cpp
                 ../test/malloc_probe.cpp)
  target_link_libraries(rsoi_dds_test PRIVATE rsoi_transport_dds rsoi_transport_ros2 rsoi_build_flags GTest::gtest_main)
  target_include_directories(rsoi_dds_test PRIVATE ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/../test)
  gtest_discover_tests(rsoi_dds_test DISCOVERY_MODE PRE_TEST
                       PROPERTIES ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/tests/support/cyclonedds_loopback.xml")
endif()
