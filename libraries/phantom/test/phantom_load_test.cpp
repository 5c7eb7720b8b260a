#include <filesystem>
#include <fstream>
#include <functional>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rsoi/phantom/phantom.hpp"

namespace rsoi::phantom {
namespace {

using nlohmann::json;

class PhantomLoad : public ::testing::Test {
 protected:
  // Writes the slab with `edit` applied and returns the error message of loading it.
  std::string Error(const std::function<void(json&)>& edit) {
    std::ifstream in(std::string(RSOI_PHANTOM_DIR) + "/slab.json");
    json doc = json::parse(in);
    edit(doc);
    return ErrorOf(doc.dump());
  }
  std::string ErrorOf(const std::string& text) {
    std::ofstream(path_) << text;
    try {
      Phantom::Load(path_);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "<loaded>";
  }
  std::string path_ =
      (std::filesystem::temp_directory_path() /
       ("phantom_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + ".json"))
          .string();
};

TEST_F(PhantomLoad, TheShippedFilesLoad) {
  EXPECT_EQ(Error([](json&) {}), "<loaded>");
  EXPECT_NO_THROW(Phantom::Load(std::string(RSOI_PHANTOM_DIR) + "/prostate.json"));
}

TEST_F(PhantomLoad, AMissingFileSaysSo) {
  try {
    Phantom::Load("/nonexistent/p.json");
    ADD_FAILURE() << "loaded a file that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/p.json: cannot open the phantom file");
  }
}

TEST_F(PhantomLoad, ASyntaxErrorGivesTheLineAndColumn) {
  const std::string e = ErrorOf("{\n  \"name\": }");
  EXPECT_EQ(e.rfind(path_ + ": JSON syntax error: ", 0), 0u) << e;
  EXPECT_NE(e.find("line 2, column 11"), std::string::npos) << e;
}

TEST_F(PhantomLoad, BadValuesNameThePointerTheExpectationAndTheValue) {
  EXPECT_EQ(Error([](json& d) { d["lump"]["radius_m"] = -1; }),
            path_ + ": /lump/radius_m: expected a number > 0, got -1");
  EXPECT_EQ(Error([](json& d) { d["tissue"]["soft"]["k"] = "stiff"; }),
            path_ + ": /tissue/soft/k: expected a number > 0, got \"stiff\"");
  EXPECT_EQ(Error([](json& d) { d["tissue"]["lump"].erase("n"); }),
            path_ + ": /tissue/lump/n: expected a number in [1, 3], got nothing");
  EXPECT_EQ(Error([](json& d) { d["footprint_m"] = {0.1}; }),
            path_ + ": /footprint_m: expected an array of 2 numbers in [0.001, 10], got [0.1]");
  EXPECT_EQ(Error([](json& d) { d["texture"]["base_rgb"][1] = 2; }),
            path_ + ": /texture/base_rgb/1: expected a number in [0, 1], got 2");
  EXPECT_EQ(Error([](json& d) { d["format"] = "phantom/2"; }),
            path_ + ": /format: expected \"rsoi.phantom/1\", got \"phantom/2\"");
  EXPECT_EQ(Error([](json& d) { d.erase("surface"); }), path_ + ": /surface: expected an object, got nothing");
}

TEST_F(PhantomLoad, UnknownKeysAreRejected) {
  EXPECT_EQ(Error([](json& d) { d["lump"]["radius"] = 0.01; }),
            path_ +
                ": /lump/radius: expected one of the keys center_m, radius_m, depth_m, blend_m, got the unknown key "
                "\"radius\"");
}

TEST_F(PhantomLoad, TheLumpMustLieInsideThePhantom) {
  EXPECT_EQ(
      Error([](json& d) {
        d["lump"]["center_m"] = {0.05, 0.11};
      }),
      path_ + ": /lump/center_m: expected a point [x, y] inside the footprint [0, 0.1] x [0, 0.1], got [0.05,0.11]");
  EXPECT_EQ(
      Error([](json& d) { d["lump"]["depth_m"] = 0.03; }),
      path_ +
          ": /lump/depth_m: expected a number > 0 and below the surface height at /lump/center_m (0.02 m), got 0.03");
}

// Found reading the loader for the phantom fuzz target (tests/fuzz/corpus/phantom/regress_*):
// get<int>() wrapped 4294967297 to 1, which passed the range check.
TEST_F(PhantomLoad, OctavesBeyondAnIntAreRefusedNotWrapped) {
  EXPECT_EQ(Error([](json& d) { d["texture"]["octaves"] = 4294967297LL; }),
            path_ + ": /texture/octaves: expected an integer in [1, 8], got 4294967297");
  EXPECT_EQ(Error([](json& d) { d["texture"]["octaves"] = 8; }), "<loaded>");
}

}  // namespace
}  // namespace rsoi::phantom
