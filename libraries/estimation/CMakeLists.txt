# rsoi_estimation: what the online tissue estimators share (contact session and indentation
# geometry, RLS with forgetting, convergence monitor, non-finite input guard, the estimator
# component base) and their models. A static, position-independent library linked into each
# estimator plugin; it depends on the SDK only, as a plugin would.
add_library(rsoi_estimation STATIC src/contact_session.cpp src/estimator_component.cpp src/hunt_crossley_rls.cpp
                                   src/multi_estimator.cpp)
set_target_properties(rsoi_estimation PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                                 VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(rsoi_estimation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rsoi_estimation PUBLIC rsoi::sdk PRIVATE rsoi_build_flags)

if(RSOI_BUILD_TESTS)
  add_executable(rsoi_estimation_test test/rls_test.cpp test/contact_session_test.cpp test/hunt_crossley_rls_test.cpp
                 test/hunt_crossley_path_test.cpp test/kelvin_voigt_rls_test.cpp test/multi_estimator_test.cpp
                 test/no_allocation_test.cpp ${PROJECT_SOURCE_DIR}/tests/bench/alloc_counter.cpp)
  target_include_directories(rsoi_estimation_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/bench)
  target_link_libraries(rsoi_estimation_test PRIVATE rsoi_estimation rsoi_build_flags GTest::gtest_main)
  gtest_discover_tests(rsoi_estimation_test)
endif()

# A test-only plugin playing synthetic palpations, for the estimator plugins' tests.
if(RSOI_BUILD_TESTS)
  rsoi_add_plugin(test_palpation_player MANIFEST test/palpation_player/plugin.json
                  SOURCES test/palpation_player/palpation_player.cpp OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/test_plugins
                  NO_INSTALL)
endif()
