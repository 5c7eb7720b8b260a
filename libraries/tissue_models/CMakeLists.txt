# rsoi_tissue_models: the seven tissue models of Yamamoto (2011) Table 2.1, their batch fits,
# palpation trials (CSV, cutting of testbed recordings) and the offline validation tables.
# Static and position-independent, so estimator plugins can link it; it depends on Eigen only.
add_library(rsoi_tissue_models STATIC src/models.cpp src/fit.cpp src/csv.cpp src/trial.cpp src/validation.cpp
                                      src/report.cpp
                                      src/synthetic.cpp)
set_target_properties(rsoi_tissue_models PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                                    VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(rsoi_tissue_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rsoi_tissue_models PUBLIC Eigen3::Eigen PRIVATE rsoi_build_flags)

# The offline validation tool, next to rsoi in bin/ (build tree and install).
add_executable(rsoi-tissue-validate tool/validate_main.cpp)
target_link_libraries(rsoi-tissue-validate PRIVATE rsoi_tissue_models CLI11::CLI11 rsoi_build_flags)
install(TARGETS rsoi-tissue-validate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(RSOI_BUILD_TESTS)
  add_executable(rsoi_tissue_models_test test/models_test.cpp test/fit_test.cpp test/trial_test.cpp
                                         test/validation_test.cpp)
  target_link_libraries(rsoi_tissue_models_test PRIVATE rsoi_tissue_models rsoi_build_flags GTest::gtest_main)
  target_compile_definitions(rsoi_tissue_models_test PRIVATE
                             RSOI_TISSUE_VALIDATE="$<TARGET_FILE:rsoi-tissue-validate>")
  add_dependencies(rsoi_tissue_models_test rsoi-tissue-validate)
  gtest_discover_tests(rsoi_tissue_models_test)
endif()
