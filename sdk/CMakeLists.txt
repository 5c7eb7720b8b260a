# The SDK: the only headers plugins include, and the small library behind them.
add_library(rsoi_sdk SHARED
  src/component.cpp
  src/config.cpp
  src/ports.cpp
  src/describe.cpp)
add_library(rsoi::sdk ALIAS rsoi_sdk)
target_include_directories(rsoi_sdk PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(rsoi_sdk PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json rsoi_build_flags)
target_compile_features(rsoi_sdk PUBLIC cxx_std_20)
set_target_properties(rsoi_sdk PROPERTIES OUTPUT_NAME rsoi_sdk VERSION ${PROJECT_VERSION} SOVERSION 0 EXPORT_NAME sdk)

install(TARGETS rsoi_sdk EXPORT rsoiTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/rsoi DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

if(RSOI_BUILD_TESTS)
  add_executable(rsoi_sdk_test test/ports_test.cpp test/config_test.cpp test/component_test.cpp test/describe_test.cpp
                               test/camera_model_test.cpp)
  target_link_libraries(rsoi_sdk_test PRIVATE rsoi::sdk rsoi_build_flags GTest::gtest_main)
  gtest_discover_tests(rsoi_sdk_test DISCOVERY_MODE PRE_TEST)
endif()
