# The runtime behind the SDK contract: one static library per concern, and the rsoi binary.

# Schemas compiled into the runtime (re-generated when the schema files change).
set(schema_dir ${PROJECT_SOURCE_DIR}/manifests/schema)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${schema_dir}/manifest.schema.json ${schema_dir}/plugin.schema.json)
file(READ ${schema_dir}/manifest.schema.json RSOI_MANIFEST_SCHEMA)
file(READ ${schema_dir}/plugin.schema.json RSOI_PLUGIN_SCHEMA)
configure_file(schema/embedded_schemas.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/schema/embedded_schemas.hpp @ONLY)

add_library(rsoi_common STATIC common/diagnostic.cpp common/text.cpp schema/json_schema.cpp)
target_include_directories(rsoi_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(rsoi_common PUBLIC nlohmann_json::nlohmann_json valijson fmt::fmt PRIVATE rsoi_build_flags)

add_library(rsoi_loader STATIC loader/plugin_info.cpp loader/library.cpp)
target_compile_definitions(rsoi_loader PRIVATE RSOI_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}")
target_link_libraries(rsoi_loader PUBLIC rsoi_common rsoi::sdk Boost::filesystem ${CMAKE_DL_LIBS} PRIVATE rsoi_build_flags)

add_library(rsoi_manifest STATIC manifest/manifest.cpp manifest/semantics.cpp manifest/ros2_semantics.cpp graph/graph.cpp)
target_link_libraries(rsoi_manifest PUBLIC rsoi_loader PRIVATE rsoi::ros2 rsoi_build_flags)

add_library(rsoi_transport_intra STATIC transport/intra/channel.cpp)
target_link_libraries(rsoi_transport_intra PUBLIC rsoi_manifest rsoi::sdk PRIVATE rsoi_build_flags)

add_subdirectory(transport/dds)
add_subdirectory(transport/ros2)

# The recorder: port streams to MCAP through the ROS 2 mapping, on a thread of its own.
add_library(rsoi_record STATIC record/recorder.cpp)
target_link_libraries(rsoi_record PUBLIC rsoi::sdk rsoi::ros2 rsoi::mcap nlohmann_json::nlohmann_json fmt::fmt Threads::Threads
                      PRIVATE rsoi_build_flags)
target_include_directories(rsoi_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_library(rsoi_exec STATIC exec/instance.cpp exec/local_instances.cpp exec/wiring.cpp exec/executor.cpp exec/modes.cpp
            exec/recording.cpp exec/run_report.cpp exec/deployment.cpp exec/progress.cpp)
target_link_libraries(rsoi_exec PUBLIC rsoi_transport_intra rsoi_transport_dds rsoi_transport_ros2 rsoi_manifest rsoi_record spdlog::spdlog fmt::fmt
                      Threads::Threads PRIVATE rsoi_build_flags)
target_compile_definitions(rsoi_exec PRIVATE RSOI_VERSION="${PROJECT_VERSION}")

add_library(rsoi_cli STATIC cli/commands.cpp cli/topic_commands.cpp)
target_link_libraries(rsoi_cli PUBLIC rsoi_exec rsoi_conformance PRIVATE rsoi_build_flags)

add_executable(rsoi cli/main.cpp)
target_link_libraries(rsoi PRIVATE rsoi_cli CLI11::CLI11 rsoi_build_flags)
set_target_properties(rsoi PROPERTIES BUILD_RPATH "$ORIGIN/../lib" INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS rsoi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${schema_dir}/manifest.schema.json ${schema_dir}/plugin.schema.json DESTINATION ${CMAKE_INSTALL_DATADIR}/rsoi/schema)

if(RSOI_BUILD_TESTS)
  add_executable(rsoi_framework_test
    common/test/text_test.cpp
    schema/test/json_schema_test.cpp
    loader/test/loader_test.cpp
    graph/test/graph_test.cpp
    transport/intra/test/channel_test.cpp
    exec/test/histogram_test.cpp
    exec/test/deployment_test.cpp
    exec/test/progress_test.cpp
    cli/test/resolve_manifest_test.cpp
    record/test/recorder_test.cpp)
  target_link_libraries(rsoi_framework_test PRIVATE rsoi_cli rsoi_test_harness rsoi_build_flags GTest::gtest_main)
  target_compile_definitions(rsoi_framework_test PRIVATE
    RSOI_TEST_PLUGIN_DIR="${PROJECT_BINARY_DIR}/test_plugins"
    RSOI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(rsoi_framework_test rsoi_test_plugins)
  gtest_discover_tests(rsoi_framework_test DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
endif()
