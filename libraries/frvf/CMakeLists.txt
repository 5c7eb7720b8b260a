# rsoi_frvf: the point-cloud forbidden-region virtual fixture (offline filters with PCL, a
# warm-started k-d tree for the 1 kHz force query, the stiffness bound). A static,
# position-independent library linked into the virtual_fixture plugins, like rsoi_phantom.
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search features filters surface)

add_library(rsoi_frvf STATIC src/kd_tree.cpp src/fixture.cpp)
set_target_properties(rsoi_frvf PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                           VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(rsoi_frvf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(rsoi_frvf SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(rsoi_frvf PRIVATE ${PCL_DEFINITIONS})
# Under AddressSanitizer Eigen stops trusting malloc's 16-byte alignment and switches to its
# hand-made aligned allocator, while Debian's PCL (not instrumented) keeps plain malloc: a
# pcl::PointCloud allocated inside PCL and freed here would be freed the wrong way. Keep this
# file's Eigen allocation the same as PCL's (malloc is 16-byte aligned under ASan too).
if(RSOI_SANITIZE MATCHES "address")
  target_compile_definitions(rsoi_frvf PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
  # The shared precompiled Eigen was compiled without that macro, so it cannot be used here.
  set_property(TARGET rsoi_frvf PROPERTY RSOI_NO_PCH ON)
endif()
# PCL's header templates instantiated here have function-local statics; GCC makes them
# STB_GNU_UNIQUE symbols, which keep a plugin mapped after dlclose (the conformance suite's
# "unloads" check). Plain local statics are enough in a library private to one plugin.
target_compile_options(rsoi_frvf PRIVATE $<$<CXX_COMPILER_ID:GNU>:-fno-gnu-unique>)
target_link_libraries(rsoi_frvf PUBLIC Eigen3::Eigen PRIVATE ${PCL_LIBRARIES} rsoi_build_flags)

if(RSOI_BUILD_TESTS)
  add_executable(rsoi_frvf_test test/kd_tree_test.cpp test/fixture_test.cpp)
  target_link_libraries(rsoi_frvf_test PRIVATE rsoi_frvf rsoi_build_flags GTest::gtest_main)
  gtest_discover_tests(rsoi_frvf_test)

  # The dissertation's studies (4.3.4) on the phantom seen by the simulated camera: CSV + PNG here.
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  add_executable(rsoi_frvf_study_test test/frvf_study_test.cpp)
  target_include_directories(rsoi_frvf_study_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(rsoi_frvf_study_test PRIVATE rsoi_frvf rsoi_phantom rsoi_camera_sim rsoi_test_harness opencv_core opencv_imgproc
                        opencv_imgcodecs rsoi_build_flags GTest::gtest_main)
  target_compile_definitions(rsoi_frvf_study_test PRIVATE RSOI_PHANTOM_DIR="${PROJECT_SOURCE_DIR}/manifests/phantoms"
                             RSOI_STUDY_DIR="${CMAKE_CURRENT_BINARY_DIR}" RSOI_PLUGIN_DIR="${RSOI_PLUGIN_OUTPUT_DIR}")
  add_dependencies(rsoi_frvf_study_test stereo_camera_sim stereo_reconstruction forbidden_region)
  gtest_discover_tests(rsoi_frvf_study_test PROPERTIES TIMEOUT 600)
endif()
