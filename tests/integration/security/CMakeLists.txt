# DDS Security across rsoi processes on loopback: `rsoi security init` for a manifest, secured
# runs, an unauthenticated participant and an identity without permission, refused certificates.
# The tests start processes (and Cyclone's handshakes cost CPU): RUN_SERIAL.
add_executable(rsoi_security_test security_test.cpp)
target_include_directories(rsoi_security_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(rsoi_security_test PRIVATE rsoi_transport_dds nlohmann_json::nlohmann_json rsoi_build_flags
                      GTest::gtest_main)
target_compile_definitions(rsoi_security_test PRIVATE RSOI_BINARY="$<TARGET_FILE:rsoi>"
                           RSOI_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/test_plugins")
add_dependencies(rsoi_security_test rsoi rsoi_test_plugins csv_sink)
gtest_discover_tests(rsoi_security_test DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                     PROPERTIES ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/tests/support/cyclonedds_loopback.xml"
                                TIMEOUT 90 RUN_SERIAL TRUE)
