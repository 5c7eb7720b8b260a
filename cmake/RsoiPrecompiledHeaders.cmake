# Precompiled headers for the in-tree build (not part of the installed SDK).
#
# Every translation unit parses the SDK's Eigen (Core, Geometry) and a good part of the standard
# library, every test GoogleTest, the vision code OpenCV. rsoi_precompile_headers() compiles each
# set once, in a host target, and points every in-tree C++ target at the matching host
# (PRECOMPILE_HEADERS_REUSE_FROM):
#
#   rsoi_pch_pic     libraries and plugins (-fPIC): the standard library and Eigen
#   rsoi_pch_opencv  the same plus OpenCV core and imgproc, for PIC targets that use OpenCV
#   rsoi_pch_test    test executables (-fPIE): the PIC set plus GoogleTest
#
# Measured (user + sys CPU, 2-core VM): a plugin source 6.1 -> 5.3 s, a test source 8.6 -> 6.9 s;
# each host costs about 10 s once. nlohmann-json is left out: GCC loads a PCH whole, and with
# json in it (170 MB instead of 130) the sources that do not use json lost what those that do
# gained. PCL is used by three sources only, so it is not precompiled either.
#
# A PCH only applies when the compile flags match its host's; -Winvalid-pch (an error with
# RSOI_WERROR) makes a mismatch fail the build instead of silently compiling without it. A
# target opts out with set_property(TARGET t PROPERTY RSOI_NO_PCH ON) (e.g. one that defines a
# macro changing Eigen). Tools with one source file gain nothing and are left alone.
# -DRSOI_PRECOMPILE_HEADERS=OFF builds without (then every file must include what it uses, which
# the out-of-tree sdk_consumer test and such a build check). With ccache, PCH compiles are cached
# only with CCACHE_SLOPPINESS=pch_defines,time_macros (scripts/lib.sh sets it).
include_guard(GLOBAL)

set(rsoi_pch_common <algorithm> <cmath> <functional> <map> <memory> <optional> <string> <string_view>
    <vector> <Eigen/Core> <Eigen/Geometry>)

function(rsoi_pch_host target type)
  set(src ${PROJECT_BINARY_DIR}/pch/${target}.cpp)
  if(type STREQUAL "EXECUTABLE")
    file(CONFIGURE OUTPUT ${src} CONTENT "// Hosts the precompiled headers of the test executables.\nint main() { return 0; }\n")
    add_executable(${target} EXCLUDE_FROM_ALL ${src})
  else()
    file(CONFIGURE OUTPUT ${src} CONTENT "// Hosts precompiled headers for the libraries and plugins.\n")
    add_library(${target} OBJECT EXCLUDE_FROM_ALL ${src})
  endif()
  target_link_libraries(${target} PRIVATE rsoi_build_flags Eigen3::Eigen ${ARGN})
  target_precompile_headers(${target} PRIVATE ${rsoi_pch_common})
endfunction()

# Every target defined under `dir`, recursively.
function(rsoi_targets_under dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(d IN LISTS subdirs)
    rsoi_targets_under(${d} more)
    list(APPEND targets ${more})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

# True when `target` links any of the libraries after `out` directly.
function(rsoi_links_any target out)
  get_target_property(libs ${target} LINK_LIBRARIES)
  set(${out} OFF PARENT_SCOPE)
  foreach(lib IN LISTS ARGN)
    if(libs AND lib IN_LIST libs)
      set(${out} ON PARENT_SCOPE)
    endif()
  endforeach()
endfunction()

# Through a PCH, GCC 12 reports the bogus -Warray-bounds and -Wstringop-overflow inside
# std::string's operator+ that it keeps quiet otherwise (reproduced with a PCH of <string> alone
# on `std::string("...") + "/" + name`; the same family as the -Wrestrict one rsoi_build_flags
# turns off). With -Werror that fails these tests, which build paths that way; they compile
# without a PCH. A new test failing so under a PCH only belongs here too.
set(rsoi_pch_gcc12_string_warnings rsoi_phantom_test rsoi_tissue_models_test rsoi_stereo_test rsoi_frvf_study_test
    rsoi_conformance_test)

function(rsoi_precompile_headers)
  target_compile_options(rsoi_build_flags INTERFACE -Winvalid-pch)
  rsoi_pch_host(rsoi_pch_pic LIBRARY)
  rsoi_pch_host(rsoi_pch_opencv LIBRARY ${OpenCV_LIBS})
  target_precompile_headers(rsoi_pch_opencv PRIVATE <opencv2/core.hpp> <opencv2/imgproc.hpp>)
  if(TARGET GTest::gtest)
    rsoi_pch_host(rsoi_pch_test EXECUTABLE GTest::gtest)
    target_precompile_headers(rsoi_pch_test PRIVATE <gtest/gtest.h>)
  endif()

  rsoi_targets_under(${PROJECT_SOURCE_DIR} targets)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    get_target_property(opt_out ${t} RSOI_NO_PCH)
    # The project's own C++ targets are the ones with its warning flags (not generated C code).
    rsoi_links_any(${t} own rsoi_build_flags)
    if(opt_out OR NOT own OR t MATCHES "^rsoi_pch_" OR t IN_LIST rsoi_pch_gcc12_string_warnings)
      continue()
    endif()
    # OpenCV directly, or through the two libraries that export it.
    rsoi_links_any(${t} uses_opencv opencv_core rsoi_stereo rsoi_stiffness_map)
    rsoi_links_any(${t} uses_gtest GTest::gtest GTest::gtest_main rsoi_test_harness)
    if(type STREQUAL "EXECUTABLE")
      if(uses_gtest AND TARGET rsoi_pch_test)
        set(host rsoi_pch_test)
      else()
        continue()
      endif()
    elseif(type MATCHES "^(STATIC_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|OBJECT_LIBRARY)$")
      set(host rsoi_pch_pic)
      if(uses_opencv)
        set(host rsoi_pch_opencv)
      endif()
    else()
      continue()
    endif()
    set_property(TARGET ${t} PROPERTY PRECOMPILE_HEADERS_REUSE_FROM ${host})
    add_dependencies(${t} ${host})
  endforeach()
endfunction()
