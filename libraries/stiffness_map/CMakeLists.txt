# rsoi_stiffness_map: the HSL stiffness map (accumulated palpation circles) and its rendering
# over video, shared by overlay/stiffness_map, the lump evaluation and the render benchmark.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
add_library(rsoi_stiffness_map STATIC src/stiffness_map.cpp)
set_target_properties(rsoi_stiffness_map PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                                    VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(rsoi_stiffness_map PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(rsoi_stiffness_map SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rsoi_stiffness_map PUBLIC Eigen3::Eigen opencv_core opencv_imgproc PRIVATE rsoi_build_flags)

if(RSOI_BUILD_TESTS)
  add_executable(rsoi_stiffness_map_test test/stiffness_map_test.cpp)
  target_link_libraries(rsoi_stiffness_map_test PRIVATE rsoi_stiffness_map rsoi_build_flags GTest::gtest_main)
  gtest_discover_tests(rsoi_stiffness_map_test)
endif()
