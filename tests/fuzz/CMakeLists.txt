# Fuzz targets (README "Fuzzing"): one LLVMFuzzerTestOneInput per input that crosses a trust
# boundary, each calling the real entry point. With RSOI_BUILD_FUZZERS (clang, build-fuzz/ made by
# scripts/fuzz) each links libFuzzer; in every other build each links corpus_driver.cpp instead and
# ctest runs the checked-in corpus corpus/<target>/ through it (Fuzz.<target>), so every input
# that once crashed stays a regression test.
set(RSOI_FUZZ_CORPUS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(RSOI_FUZZ_TARGETS "" CACHE INTERNAL "")

# rsoi_add_fuzzer(NAME SOURCES ... LINK ... [INCLUDES ...])
function(rsoi_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LINK;INCLUDES" ${ARGN})
  set(target fuzz_${name})
  if(RSOI_BUILD_FUZZERS)
    add_executable(${target} ${F_SOURCES})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} ${F_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/corpus_driver.cpp)
    add_test(NAME Fuzz.${name} COMMAND ${target} ${RSOI_FUZZ_CORPUS_DIR}/${name})
    set_tests_properties(Fuzz.${name} PROPERTIES TIMEOUT 300)
  endif()
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${F_INCLUDES})
  target_link_libraries(${target} PRIVATE ${F_LINK} rsoi_build_flags)
  target_compile_definitions(${target} PRIVATE RSOI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  set(RSOI_FUZZ_TARGETS ${RSOI_FUZZ_TARGETS} ${target} CACHE INTERNAL "")
endfunction()

rsoi_add_fuzzer(manifest SOURCES manifest_fuzz.cpp LINK rsoi_manifest)
rsoi_add_fuzzer(phantom SOURCES phantom_fuzz.cpp LINK rsoi_phantom)
rsoi_add_fuzzer(calibration SOURCES calibration_fuzz.cpp LINK rsoi_stereo)
rsoi_add_fuzzer(trial_csv SOURCES trial_csv_fuzz.cpp LINK rsoi_tissue_models)
rsoi_add_fuzzer(mcap SOURCES mcap_fuzz.cpp LINK rsoi::mcap)
rsoi_add_fuzzer(ros2_cdr SOURCES ros2_cdr_fuzz.cpp LINK rsoi::ros2)
rsoi_add_fuzzer(dds_wire SOURCES dds_wire_fuzz.cpp LINK rsoi_transport_dds)
rsoi_add_fuzzer(live_view_client SOURCES live_view_client_fuzz.cpp LINK rsoi_client_protocol)
# The bridge is a plugin (a module): its wire code is compiled into the target.
set(igtl_src ${PROJECT_SOURCE_DIR}/plugins/bridge/openigtlink/src)
rsoi_add_fuzzer(openigtlink SOURCES openigtlink_fuzz.cpp ${igtl_src}/wire.cpp LINK rsoi::sdk rsoi_openigtlink
                INCLUDES ${igtl_src})

# Every target, for scripts/fuzz.
add_custom_target(rsoi_fuzzers DEPENDS ${RSOI_FUZZ_TARGETS})

# The binary seeds' generator (run by hand, see make_seeds.cpp): not a test; in both builds.
add_executable(fuzz_make_seeds make_seeds.cpp ${igtl_src}/wire.cpp)
target_include_directories(fuzz_make_seeds PRIVATE ${igtl_src})
target_link_libraries(fuzz_make_seeds PRIVATE rsoi_transport_dds rsoi::ros2 rsoi::mcap rsoi_openigtlink rsoi_build_flags)
set_target_properties(fuzz_make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
