# rsoi_camera_sim: the simulated stereo head's pinhole model (optical frame, projection, the
# rectified right camera, its CameraInfo). A static, position-independent library linked into
# stereo_camera_sim and into the tests that build scenes the simulated camera sees.
add_library(rsoi_camera_sim STATIC src/pinhole.cpp)
set_target_properties(rsoi_camera_sim PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                                 VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(rsoi_camera_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rsoi_camera_sim PUBLIC rsoi::sdk Eigen3::Eigen PRIVATE rsoi_build_flags)

if(RSOI_BUILD_TESTS)
  add_executable(rsoi_camera_sim_test test/pinhole_test.cpp)
  target_link_libraries(rsoi_camera_sim_test PRIVATE rsoi_camera_sim rsoi_build_flags GTest::gtest_main)
  gtest_discover_tests(rsoi_camera_sim_test)
endif()
