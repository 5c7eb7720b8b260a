# rsoi_registration: rigid registration between the robot, camera and patient-local frames
# (the three-point local frame and the least-squares rigid fit). Static, position-independent,
# linked into plugins; depends on the SDK (message types) and Eigen only.
add_library(rsoi_registration STATIC src/registration.cpp)
set_target_properties(rsoi_registration PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                                   VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(rsoi_registration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rsoi_registration PUBLIC rsoi::sdk PRIVATE rsoi_build_flags)

if(RSOI_BUILD_TESTS)
  add_executable(rsoi_registration_test test/registration_test.cpp)
  target_link_libraries(rsoi_registration_test PRIVATE rsoi_registration rsoi_build_flags GTest::gtest_main)
  gtest_discover_tests(rsoi_registration_test)
endif()
