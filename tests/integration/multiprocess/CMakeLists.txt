# Deployments split over several rsoi processes on loopback (Cyclone DDS), run from the source
# tree. CYCLONEDDS_URI pins Cyclone to the loopback interface with unicast discovery, so the tests
# need no network and never reach one.
add_executable(rsoi_multiprocess_test multiprocess_test.cpp ../teleoperation/csv_table.cpp)
target_include_directories(rsoi_multiprocess_test PRIVATE ../teleoperation ${PROJECT_SOURCE_DIR}/tests/support ${PROJECT_SOURCE_DIR}/framework/transport/dds/test)
target_link_libraries(rsoi_multiprocess_test PRIVATE rsoi_transport_dds nlohmann_json::nlohmann_json rsoi_build_flags
                      GTest::gtest_main)
target_compile_definitions(rsoi_multiprocess_test PRIVATE RSOI_BINARY="$<TARGET_FILE:rsoi>"
                           RSOI_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/test_plugins")
add_dependencies(rsoi_multiprocess_test rsoi rsoi_test_plugins csv_sink)
gtest_discover_tests(rsoi_multiprocess_test DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/tests/support/cyclonedds_loopback.xml"
                                TIMEOUT 60)

# The whole RSOI system over two processes (tests/integration/multiprocess/README.md): on loopback
# against its one-process run, and across two network namespaces (skipped without CAP_NET_ADMIN).
# Each test runs the system for 40 s of real time: serial, so that the rest of the suite does not
# starve the real-time loops (and they do not slow it).
add_executable(rsoi_two_computers_test two_computers_test.cpp ../teleoperation/csv_table.cpp)
target_include_directories(rsoi_two_computers_test PRIVATE ../teleoperation ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(rsoi_two_computers_test PRIVATE nlohmann_json::nlohmann_json rsoi_build_flags GTest::gtest_main)
target_compile_definitions(rsoi_two_computers_test PRIVATE RSOI_BINARY="$<TARGET_FILE:rsoi>"
                           RSOI_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/test_plugins")
add_dependencies(rsoi_two_computers_test rsoi rsoi_test_plugins rsoi_programs)
if(TARGET link_emulator)
  target_compile_definitions(rsoi_two_computers_test PRIVATE RSOI_LINK_EMULATOR="$<TARGET_FILE:link_emulator>")
  add_dependencies(rsoi_two_computers_test link_emulator)
endif()
gtest_discover_tests(rsoi_two_computers_test DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/tests/support/cyclonedds_loopback.xml"
                                TIMEOUT 240 RUN_SERIAL TRUE PROCESSORS 2)
