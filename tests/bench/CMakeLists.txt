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

# rsoi_overlay_bench: the stiffness overlay's render time at 1280 x 768 (one core).
add_executable(rsoi_overlay_bench stiffness_overlay_bench.cpp)
target_link_libraries(rsoi_overlay_bench PRIVATE rsoi_stiffness_map benchmark::benchmark rsoi_build_flags)
set_target_properties(rsoi_overlay_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# rsoi_estimation_bench  Google Benchmark: per-update cost of each online tissue estimator
add_executable(rsoi_estimation_bench estimation_bench.cpp alloc_counter.cpp)
target_link_libraries(rsoi_estimation_bench PRIVATE rsoi_estimation benchmark::benchmark rsoi_build_flags)
set_target_properties(rsoi_estimation_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
