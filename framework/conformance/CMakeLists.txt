# The conformance suite and the deployment test harness, as a library (rsoi::conformance) used by
# `rsoi conformance` and by plugin authors' GoogleTests (rsoi/testing/conformance_gtest.hpp,
# rsoi/testing/deployment.hpp). It drives plugins through the runtime's loader, lifecycle and
# deployments, so it is part of the runtime layer (framework/), not of the SDK (sdk/) that
# plugins compile against — the SDK depends on nothing above it. Its installed headers name SDK
# types only.
add_library(rsoi_conformance SHARED src/conformance.cpp src/rig.cpp src/samples.cpp src/deployment.cpp)
add_library(rsoi::conformance ALIAS rsoi_conformance)
target_include_directories(rsoi_conformance PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(rsoi_conformance PUBLIC rsoi::sdk PRIVATE rsoi_exec rsoi_build_flags)
set_target_properties(rsoi_conformance PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0 EXPORT_NAME conformance
                      INSTALL_RPATH "$ORIGIN")

install(TARGETS rsoi_conformance EXPORT rsoiTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/rsoi DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The CMake package (find_package(rsoi)): exported targets, config, version, rsoi_add_plugin.
include(CMakePackageConfigHelpers)
set(rsoi_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/rsoi)
install(EXPORT rsoiTargets NAMESPACE rsoi:: DESTINATION ${rsoi_cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/sdk/cmake/rsoiConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/rsoiConfig.cmake
                              INSTALL_DESTINATION ${rsoi_cmake_dir} PATH_VARS CMAKE_INSTALL_BINDIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/rsoiConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/rsoiConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/rsoiConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/sdk/cmake/RsoiPlugin.cmake
        DESTINATION ${rsoi_cmake_dir})
