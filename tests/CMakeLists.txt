add_subdirectory(plugins)
add_subdirectory(peers)  # the simulated dVRK (crtk_psm_peer): for tests, benchmarks and manifests/palpation_dvrk.json
if(RSOI_BUILD_TESTS)
  add_library(rsoi_test_harness STATIC support/harness.cpp)
  target_include_directories(rsoi_test_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_link_libraries(rsoi_test_harness PUBLIC rsoi_exec GTest::gtest PRIVATE rsoi_build_flags)
  add_subdirectory(manifests)
  add_subdirectory(integration)
  add_subdirectory(conformance)
  add_subdirectory(docs)  # plugin READMEs' port tables against plugin.json
  add_subdirectory(interop)
endif()
if(RSOI_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The installed SDK as a stranger uses it (tests/sdk_consumer/run.sh). Not with sanitizers: an
# uninstrumented consumer cannot load instrumented libraries.
if(RSOI_BUILD_TESTS AND NOT RSOI_SANITIZE)
  add_test(NAME SdkConsumer.InstalledPackageBuildsAndPassesConformance
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sdk_consumer/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR}/sdk_consumer_work)
  set_tests_properties(SdkConsumer.InstalledPackageBuildsAndPassesConformance PROPERTIES TIMEOUT 900)
  add_test(NAME Installed.EveryExampleManifestRunsByNameFromTheInstall
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/installed/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR}/installed_work)
  set_tests_properties(Installed.EveryExampleManifestRunsByNameFromTheInstall PROPERTIES TIMEOUT 600)
endif()
