find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

# The per-frame noise loop (renderer.cpp, Levels) is vectorised with the dynamic cost model
# (GCC's -O2 default, "very cheap", leaves it scalar), and no version may fuse a multiply and
# an add, so every clone writes the same bytes. Both targets below compile this file.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(src/renderer.cpp PROPERTIES COMPILE_OPTIONS "-fvect-cost-model=dynamic;-ffp-contract=off"
                                                         SKIP_PRECOMPILE_HEADERS ON)
endif()

rsoi_add_plugin(stereo_camera_sim MANIFEST plugin.json
                SOURCES src/stereo_camera_sim.cpp src/renderer.cpp
                LINK rsoi_phantom rsoi_camera_sim)

# The tests drive whole deployments and also call the renderer directly (timing, PNGs).
rsoi_add_plugin_test(stereo_camera_sim test/stereo_camera_sim_test.cpp test/renderer_test.cpp src/renderer.cpp)
if(TARGET stereo_camera_sim_test)
  target_include_directories(stereo_camera_sim_test PRIVATE src)
  target_include_directories(stereo_camera_sim_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(stereo_camera_sim_test PRIVATE rsoi_phantom rsoi_camera_sim ${OpenCV_LIBS})
  target_compile_definitions(stereo_camera_sim_test PRIVATE RSOI_PHANTOM_DIR="${PROJECT_SOURCE_DIR}/manifests/phantoms"
                             RSOI_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
endif()
add_dependencies(stereo_camera_sim rsoi_data)
