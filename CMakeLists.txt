cmake_minimum_required(VERSION 3.25)
project(rsoi VERSION 0.1.0 LANGUAGES C CXX)

# ---- options ---------------------------------------------------------------------------------
option(RSOI_WERROR "Treat compiler warnings as errors" OFF)
set(RSOI_SANITIZE "" CACHE STRING "Sanitizers to build with: address,undefined | thread | empty")
option(RSOI_BUILD_TESTS "Build unit, integration and manifest tests" ON)
# Timing programs are run by hand, not by ctest: off by default so a newcomer's first build does
# not compile them; CI (.ci/run) builds them so they keep compiling.
option(RSOI_BUILD_BENCHMARKS "Build Google Benchmark programs under tests/bench" OFF)
# libFuzzer targets (tests/fuzz) with ASan + UBSan, everything instrumented for coverage: clang only,
# in a build dir of its own (scripts/fuzz makes build-fuzz/). Off: the targets build with a plain
# driver and ctest runs their checked-in corpora.
option(RSOI_BUILD_FUZZERS "Build the libFuzzer targets of tests/fuzz (needs CMAKE_CXX_COMPILER=clang++-14)" OFF)
option(RSOI_PRECOMPILE_HEADERS "Precompile the heavy third-party headers once per build (cmake/RsoiPrecompiledHeaders.cmake)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

include(GNUInstallDirs)
# Build-tree layout mirrors the install layout so the binary finds its plugins the same way in
# both: <prefix>/bin/rsoi and <prefix>/lib/rsoi/plugins/<name>/.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(RSOI_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/lib/rsoi/plugins)
set(CMAKE_BUILD_RPATH_USE_ORIGIN ON)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# ---- dependencies (all from Debian packages; see scripts/setup) ------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(valijson REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(spdlog 1.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS filesystem)
find_package(Threads REQUIRED)
if(RSOI_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
endif()
if(RSOI_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

# ---- project-wide warnings and sanitizers, as an interface target ---------------------------
add_library(rsoi_build_flags INTERFACE)
target_compile_options(rsoi_build_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wold-style-cast -Wconversion -Wno-sign-conversion
                       -Wno-missing-field-initializers
                       # GCC 12 reports false -Wrestrict positives in std::string at -O3.
                       $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(RSOI_WERROR)
  target_compile_options(rsoi_build_flags INTERFACE -Werror)
endif()
if(RSOI_SANITIZE)
  target_compile_options(rsoi_build_flags INTERFACE -fsanitize=${RSOI_SANITIZE} -fno-omit-frame-pointer
                         -fno-sanitize-recover=all)
  target_link_options(rsoi_build_flags INTERFACE -fsanitize=${RSOI_SANITIZE})
endif()

if(RSOI_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "RSOI_BUILD_FUZZERS needs clang for libFuzzer, not ${CMAKE_CXX_COMPILER_ID} "
                        "${CMAKE_CXX_COMPILER}: configure a build dir of its own with "
                        "-DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 (scripts/fuzz does)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/sdk/cmake)
include(RsoiPlugin)

# Data files components find by relative path (FindDataFile), and the example manifests `rsoi run
# NAME` finds by name: share/rsoi in the build tree and after install, the same layout as plugins.
# tests/integration/installed checks that every manifests/*.json is listed here.
set(RSOI_EXAMPLE_MANIFESTS hello palpation palpation_dvrk palpation_slicer palpation_trials rsoi_two_computers
                            teleoperation teleoperation_model_based virtual_fixture)
list(TRANSFORM RSOI_EXAMPLE_MANIFESTS PREPEND ${PROJECT_SOURCE_DIR}/manifests/ OUTPUT_VARIABLE example_manifests)
list(TRANSFORM example_manifests APPEND .json)
add_custom_target(rsoi_data ALL
                  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/manifests/phantoms
                          ${PROJECT_BINARY_DIR}/share/rsoi/phantoms
                  COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/share/rsoi/manifests
                  COMMAND ${CMAKE_COMMAND} -E copy ${example_manifests} ${PROJECT_BINARY_DIR}/share/rsoi/manifests)
install(DIRECTORY manifests/phantoms DESTINATION ${CMAKE_INSTALL_DATADIR}/rsoi)
install(FILES ${example_manifests} DESTINATION ${CMAKE_INSTALL_DATADIR}/rsoi/manifests)

add_subdirectory(sdk)
add_subdirectory(libraries/ros2)  # the one ROS 2 mapping: type names, .msg texts, CDR (DESIGN §11)
add_subdirectory(libraries/mcap)  # MCAP files: writer, indexed and streaming reader (Foxglove's format)
add_subdirectory(framework)
add_subdirectory(framework/conformance)  # the conformance suite and the deployment test harness (rsoi::conformance): runtime-built, SDK-only headers
add_subdirectory(libraries/phantom)  # domain library for plugins: the tissue phantom model
add_subdirectory(libraries/camera_sim)  # the simulated stereo head's pinhole model (stereo_camera_sim, scene tests)
add_subdirectory(libraries/tissue_models)  # the seven tissue models, batch fits, rsoi-tissue-validate
add_subdirectory(libraries/estimation)  # online tissue estimators' shared code and models
add_subdirectory(libraries/frvf)  # domain library: the point-cloud forbidden-region virtual fixture
add_subdirectory(libraries/stereo)  # stereo calibration and reconstruction (OpenCV)
add_subdirectory(libraries/registration)  # robot, camera and local frames: three-point frame, rigid fit
add_subdirectory(libraries/stiffness_map)  # the stiffness map and its HSL overlay rendering
add_subdirectory(libraries/teleoperation)  # four-channel teleoperation: Controllers I and II, analysis, 1 kHz law
add_subdirectory(plugins)
if(RSOI_BUILD_TESTS OR RSOI_BUILD_BENCHMARKS)
  add_subdirectory(tests)
endif()
if(RSOI_BUILD_TESTS OR RSOI_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)  # the fuzz targets; their corpora as ctest regression tests
endif()

if(RSOI_PRECOMPILE_HEADERS)
  list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
  include(RsoiPrecompiledHeaders)
  rsoi_precompile_headers()
endif()
