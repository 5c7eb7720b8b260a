# rsoi_frvf: the point-cloud forbidden-region virtual fixture (offline filters with PCL, a
# warm-started k-d tree for the 1 kHz force query, the stiffness bound). A static,
# position-independent library linked into the virtual_fixture plugins, like rsoi_phantom.
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree filters)

add_library(rsoi_frvf STATIC src/kd_tree.cpp src/fixture.cpp)
set_target_properties(rsoi_frvf PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                           VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(rsoi_frvf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(rsoi_frvf SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(rsoi_frvf PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(rsoi_frvf PUBLIC Eigen3::Eigen PRIVATE ${PCL_LIBRARIES} rsoi_build_flags)

if(RSOI_BUILD_TESTS)
  add_executable(rsoi_frvf_test test/kd_tree_test.cpp test/fixture_test.cpp)
  target_link_libraries(rsoi_frvf_test PRIVATE rsoi_frvf rsoi_build_flags GTest::gtest_main)
  gtest_discover_tests(rsoi_frvf_test)
endif()
