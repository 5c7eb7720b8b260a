# rsoi_ros2: the one ROS 2 mapping (DESIGN §11) — RSOI message types <-> ROS 2 messages: type
# names, .msg texts (shipped in msg/, embedded at configure time, installed under
# share/rsoi/ros2/msg) and CDR. It depends on the SDK only, so the framework's edges (recorder,
# ROS 2 endpoints, live view) and plugins (the MCAP player) link the same code.
file(GLOB_RECURSE rsoi_ros2_msgs CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/msg
     ${CMAKE_CURRENT_SOURCE_DIR}/msg/*.msg)
list(SORT rsoi_ros2_msgs)
set(rsoi_ros2_entries "")
foreach(msg IN LISTS rsoi_ros2_msgs)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/msg/${msg} text)
  string(REGEX REPLACE "\\.msg$" "" name ${msg})
  string(APPEND rsoi_ros2_entries "    {\"${name}\", R\"rsoimsg(${text})rsoimsg\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/msg/${msg})
endforeach()
configure_file(src/msg_texts.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/rsoi/ros2/msg_texts.hpp @ONLY)

add_library(rsoi_ros2 STATIC src/cdr.cpp src/mapping.cpp)
add_library(rsoi::ros2 ALIAS rsoi_ros2)
set_target_properties(rsoi_ros2 PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                           VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(rsoi_ros2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(rsoi_ros2 PUBLIC rsoi::sdk PRIVATE rsoi_build_flags)
install(DIRECTORY msg/ DESTINATION ${CMAKE_INSTALL_DATADIR}/rsoi/ros2/msg)
# The same messages as DDS-wire IDL (rmw_cyclonedds' names: pkg::msg::dds_::Name_, @final,
# keyless), for native Cyclone programs on the other end (tests/peers/crtk_psm_peer.c).
install(DIRECTORY idl/ DESTINATION ${CMAKE_INSTALL_DATADIR}/rsoi/idl/ros2)

if(RSOI_BUILD_TESTS)
  add_executable(rsoi_ros2_test test/cdr_test.cpp test/mapping_test.cpp)
  target_link_libraries(rsoi_ros2_test PRIVATE rsoi_ros2 rsoi_build_flags GTest::gtest_main)
  gtest_discover_tests(rsoi_ros2_test)
endif()
