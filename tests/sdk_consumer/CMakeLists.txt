# A project that uses the installed RSOI package exactly as a stranger would: find_package, the
# exported targets and rsoi_add_plugin, nothing from the source tree.
cmake_minimum_required(VERSION 3.22)
project(rsoi_sdk_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)

find_package(rsoi 0.1 REQUIRED)
if(NOT TARGET rsoi::sdk OR NOT TARGET rsoi::conformance OR NOT COMMAND rsoi_add_plugin)
  message(FATAL_ERROR "the rsoi package lacks rsoi::sdk, rsoi::conformance or rsoi_add_plugin")
endif()
message(STATUS "rsoi ${rsoi_VERSION}: ${RSOI_EXECUTABLE}")

rsoi_add_plugin(vector_limiter MANIFEST plugin.json SOURCES src/vector_limiter.cpp)

# A plain program on the conformance API (no GoogleTest).
add_executable(consumer_conformance src/conformance_main.cpp)
target_link_libraries(consumer_conformance PRIVATE rsoi::conformance)
target_compile_definitions(consumer_conformance PRIVATE PLUGIN_JSON="$<TARGET_FILE_DIR:vector_limiter>/plugin.json")
add_dependencies(consumer_conformance vector_limiter)

# A whole deployment of this plugin with an installed one, on the SDK's deployment test harness.
add_executable(consumer_deployment src/deployment_main.cpp)
target_link_libraries(consumer_deployment PRIVATE rsoi::conformance rsoi::sdk)
target_compile_definitions(consumer_deployment PRIVATE PLUGIN_DIR="$<TARGET_FILE_DIR:vector_limiter>"
                           INSTALLED_PLUGIN_DIR="$<TARGET_FILE_DIR:rsoi::sdk>/rsoi/plugins")
add_dependencies(consumer_deployment vector_limiter)
