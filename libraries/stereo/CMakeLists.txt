# rsoi_stereo: stereo calibration and reconstruction with OpenCV (chessboard calibration, block
# and semi-global matching, hole interpolation, reprojection). A static, position-independent
# library linked into the vision plugins and the calibration tool.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)

add_library(rsoi_stereo STATIC src/calibration.cpp src/disparity.cpp src/reconstruction.cpp)
set_target_properties(rsoi_stereo PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                             VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(rsoi_stereo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(rsoi_stereo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rsoi_stereo PUBLIC rsoi::sdk ${OpenCV_LIBS} PRIVATE nlohmann_json::nlohmann_json rsoi_build_flags)

# rsoi-stereo-calibrate: chessboard pairs -> calibration JSON (build/bin).
add_executable(rsoi-stereo-calibrate tools/stereo_calibrate.cpp)
target_link_libraries(rsoi-stereo-calibrate PRIVATE rsoi_stereo CLI11::CLI11 rsoi_build_flags)
install(TARGETS rsoi-stereo-calibrate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Real images for the calibration and Aloe measurements: Debian's opencv-doc examples (the tests
# skip, saying so, when they are not installed).
set(RSOI_OPENCV_DATA_DIR "/usr/share/doc/opencv-doc/examples/data" CACHE PATH "opencv-doc example images")

if(RSOI_BUILD_TESTS)
  add_executable(rsoi_stereo_test test/disparity_test.cpp test/calibration_test.cpp test/aloe_test.cpp)
  target_link_libraries(rsoi_stereo_test PRIVATE rsoi_stereo nlohmann_json::nlohmann_json rsoi_build_flags
                                                 GTest::gtest_main)
  target_compile_definitions(rsoi_stereo_test PRIVATE RSOI_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}"
                             RSOI_CALIBRATE_TOOL="$<TARGET_FILE:rsoi-stereo-calibrate>"
                             RSOI_OPENCV_DATA_DIR="${RSOI_OPENCV_DATA_DIR}")
  add_dependencies(rsoi_stereo_test rsoi-stereo-calibrate)
  gtest_discover_tests(rsoi_stereo_test DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 600)
endif()

# For the plugins linking rsoi_stereo: see plugin_symbols.map.
set(RSOI_STEREO_PLUGIN_LINK_OPTIONS "-Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/plugin_symbols.map" CACHE INTERNAL "")
