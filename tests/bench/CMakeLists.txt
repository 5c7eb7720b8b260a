# Timing programs, not tests: built on request and run by hand (nothing here is registered with
# ctest, and nothing compares a wall-clock figure against a threshold).
#
#   rsoi_bench           Google Benchmark: port hop cost, framework overhead per tick (sim clock)
#   rsoi_realtime_bench  plain program: wake latency and deadline misses of a 1 kHz real-clock run

add_executable(rsoi_bench port_hop_bench.cpp tick_overhead_bench.cpp alloc_counter.cpp)
target_link_libraries(rsoi_bench PRIVATE rsoi_exec benchmark::benchmark rsoi_build_flags)
target_compile_definitions(rsoi_bench PRIVATE RSOI_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/test_plugins")
add_dependencies(rsoi_bench rsoi_test_plugins)

add_executable(rsoi_realtime_bench realtime_period_bench.cpp)
target_link_libraries(rsoi_realtime_bench PRIVATE rsoi_exec rsoi_build_flags)
target_compile_definitions(rsoi_realtime_bench PRIVATE
                           RSOI_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/test_plugins")
add_dependencies(rsoi_realtime_bench rsoi_test_plugins)

# Keep the binaries next to this file's build directory (build-*/tests/bench/), not in bin/.
set_target_properties(rsoi_bench rsoi_realtime_bench PROPERTIES
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# DDS transport: Wrench round trip (DDS and intra), point-cloud one-way latency. Compared with
# Cyclone's ddsperf in the same run by dds_vs_ddsperf.sh.
add_executable(rsoi_dds_bench dds_bench.cpp)
target_link_libraries(rsoi_dds_bench PRIVATE rsoi_exec rsoi_transport_dds benchmark::benchmark rsoi_build_flags)
target_compile_definitions(rsoi_dds_bench PRIVATE CRTK_PEER="$<TARGET_FILE:crtk_psm_peer>")
add_dependencies(rsoi_dds_bench crtk_psm_peer)
set_target_properties(rsoi_dds_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# rsoi_describe_bench: the field-list-derived CSV, JSON, finiteness, equality and DDS conversion,
# each beside a hand-written baseline of the same work.
add_executable(rsoi_describe_bench describe_bench.cpp)
target_link_libraries(rsoi_describe_bench PRIVATE rsoi_transport_dds benchmark::benchmark rsoi_build_flags)
target_include_directories(rsoi_describe_bench PRIVATE ${PROJECT_BINARY_DIR}/framework/transport/dds)
set_target_properties(rsoi_describe_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# rsoi_tissue_bench: the offline tissue-model validation on 100 trials, and per-fit costs
# (Hunt-Crossley Levenberg-Marquardt, the linear QR fits).
add_executable(rsoi_tissue_bench tissue_validate_bench.cpp)
target_link_libraries(rsoi_tissue_bench PRIVATE rsoi_tissue_models benchmark::benchmark rsoi_build_flags)
set_target_properties(rsoi_tissue_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# rsoi_stereo_bench  Google Benchmark: stereo reconstruction frames/s at 1280 x 768 beside raw StereoBM
add_executable(rsoi_stereo_bench stereo_reconstruction_bench.cpp)
target_link_libraries(rsoi_stereo_bench PRIVATE rsoi_stereo benchmark::benchmark rsoi_build_flags)
target_compile_definitions(rsoi_stereo_bench PRIVATE RSOI_OPENCV_DATA_DIR="${RSOI_OPENCV_DATA_DIR}")
set_target_properties(rsoi_stereo_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# rsoi_frvf_bench: the virtual fixture's per-tick force query against PCL's k-d tree and the
# dissertation's sort-all search, N = 1k, 10k, 100k.
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree)
add_executable(rsoi_frvf_bench frvf_bench.cpp)
target_include_directories(rsoi_frvf_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(rsoi_frvf_bench PRIVATE rsoi_frvf ${PCL_LIBRARIES} benchmark::benchmark rsoi_build_flags)
set_target_properties(rsoi_frvf_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# rsoi_overlay_bench: the stiffness overlay's render time at 1280 x 768 (one core).
add_executable(rsoi_overlay_bench stiffness_overlay_bench.cpp)
target_link_libraries(rsoi_overlay_bench PRIVATE rsoi_stiffness_map benchmark::benchmark rsoi_build_flags)
set_target_properties(rsoi_overlay_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# rsoi_teleoperation_bench  Google Benchmark: per-tick cost of Controllers I and II, one analysis grid point
add_executable(rsoi_teleoperation_bench teleoperation_bench.cpp alloc_counter.cpp)
target_link_libraries(rsoi_teleoperation_bench PRIVATE rsoi_teleoperation_component benchmark::benchmark rsoi_build_flags)
set_target_properties(rsoi_teleoperation_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# rsoi_estimation_bench  Google Benchmark: per-update cost of each online tissue estimator
add_executable(rsoi_estimation_bench estimation_bench.cpp alloc_counter.cpp)
target_link_libraries(rsoi_estimation_bench PRIVATE rsoi_estimation benchmark::benchmark rsoi_build_flags)
set_target_properties(rsoi_estimation_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# rsoi_record_bench: a recorded port's cost on the tick (tap Push), CDR encoding and MCAP writing
# per message and per byte; record_vs_dd.sh sets its write bandwidth beside dd's.
add_executable(rsoi_record_bench record_bench.cpp alloc_counter.cpp)
target_link_libraries(rsoi_record_bench PRIVATE rsoi_record benchmark::benchmark rsoi_build_flags)
set_target_properties(rsoi_record_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# rsoi_igtl_bench: bridge/openigtlink TRANSFORM one-way latency at 1 kHz and 640 x 384 rgb8 IMAGE
# throughput, each beside the reference (Debian's TrackerClient; a libOpenIGTLink image sender).
if(TARGET openigtlink AND TARGET test_igtl_scene)
  set(igtl_dir ${PROJECT_BINARY_DIR}/plugins/bridge/openigtlink)
  add_executable(rsoi_igtl_bench openigtlink_bench.cpp)
  target_link_libraries(rsoi_igtl_bench PRIVATE rsoi_exec rsoi_openigtlink benchmark::benchmark rsoi_build_flags)
  target_compile_definitions(rsoi_igtl_bench PRIVATE RSOI_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/test_plugins"
                             RSOI_PLUGIN_DIR="${RSOI_PLUGIN_OUTPUT_DIR}" RSOI_SCENE_PLUGIN_DIR="${igtl_dir}/test_plugins"
                             RSOI_IGTL_EXAMPLES="${igtl_dir}/examples")
  add_dependencies(rsoi_igtl_bench openigtlink test_igtl_scene openigtlink_examples)
  set_target_properties(rsoi_igtl_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()
# rsoi_live_view_bench: the live view's tap on a port write (unwatched, decimated, every write)
# and the server thread's per-sample work (a CDR frame, a JPEG).
add_executable(rsoi_live_view_bench live_view_bench.cpp alloc_counter.cpp)
target_link_libraries(rsoi_live_view_bench PRIVATE rsoi_exec benchmark::benchmark rsoi_build_flags)
set_target_properties(rsoi_live_view_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
