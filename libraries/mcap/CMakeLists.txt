# rsoi_mcap: an MCAP writer and reader (libraries/mcap/README.md). A static, position-independent
# library in plain C++20 with Debian's liblz4 (frame format), libzstd and zlib (CRC32); it does not
# depend on the RSOI SDK.
find_package(PkgConfig REQUIRED)
pkg_check_modules(RSOI_MCAP_DEPS REQUIRED IMPORTED_TARGET liblz4 libzstd)
find_package(ZLIB REQUIRED)

add_library(rsoi_mcap STATIC src/writer.cpp src/reader.cpp)
add_library(rsoi::mcap ALIAS rsoi_mcap)
set_target_properties(rsoi_mcap PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                                           VISIBILITY_INLINES_HIDDEN ON)
target_compile_features(rsoi_mcap PUBLIC cxx_std_20)
target_include_directories(rsoi_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rsoi_mcap PRIVATE PkgConfig::RSOI_MCAP_DEPS ZLIB::ZLIB rsoi_build_flags)

if(RSOI_BUILD_TESTS)
  add_executable(rsoi_mcap_test test/mcap_test.cpp)
  target_link_libraries(rsoi_mcap_test PRIVATE rsoi_mcap rsoi_build_flags GTest::gtest_main)
  gtest_discover_tests(rsoi_mcap_test)
endif()
