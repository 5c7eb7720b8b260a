# rsoi_teleoperation: the four-channel bilateral teleoperator of Yamamoto (2011) Ch. 3 as
# polynomials in s (Controllers I and II, Routh-Hurwitz, tracking, stability radius, margins), and
# the discrete 1 kHz law the controller plugins run. Static, position-independent, Eigen only.
add_library(rsoi_teleoperation STATIC src/polynomial.cpp src/four_channel.cpp src/analysis.cpp src/discrete.cpp)
set_target_properties(rsoi_teleoperation PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                                    VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(rsoi_teleoperation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rsoi_teleoperation PUBLIC Eigen3::Eigen PRIVATE rsoi_build_flags)

# The analysis tool, next to rsoi in bin/ (build tree and install): CSV, PNG and summary.json.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(rsoi-teleop-analysis tool/teleop_analysis_main.cpp tool/plots.cpp)
target_include_directories(rsoi-teleop-analysis SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rsoi-teleop-analysis PRIVATE rsoi_teleoperation CLI11::CLI11 nlohmann_json::nlohmann_json
                      opencv_core opencv_imgproc opencv_imgcodecs rsoi_build_flags)
install(TARGETS rsoi-teleop-analysis RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(RSOI_BUILD_TESTS)
  add_executable(rsoi_teleoperation_library_test test/polynomial_test.cpp test/four_channel_test.cpp test/analysis_test.cpp
                                         test/discrete_test.cpp)
  target_link_libraries(rsoi_teleoperation_library_test PRIVATE rsoi_teleoperation nlohmann_json::nlohmann_json
                        rsoi_build_flags GTest::gtest_main)
  target_compile_definitions(rsoi_teleoperation_library_test PRIVATE
                             RSOI_TELEOP_ANALYSIS="$<TARGET_FILE:rsoi-teleop-analysis>")
  add_dependencies(rsoi_teleoperation_library_test rsoi-teleop-analysis)
  gtest_discover_tests(rsoi_teleoperation_library_test)
endif()

# The component both controller plugins share (controller/transparent_3ch, controller/model_based):
# ports, config, stale inputs and divergence around the discrete law. Links the SDK, as a plugin.
add_library(rsoi_teleoperation_component STATIC src/controller_component.cpp)
set_target_properties(rsoi_teleoperation_component PROPERTIES POSITION_INDEPENDENT_CODE ON
                                                              CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(rsoi_teleoperation_component PUBLIC rsoi_teleoperation rsoi::sdk PRIVATE rsoi_build_flags)
