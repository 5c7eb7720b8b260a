// `rsoi run NAME`: a bare name found as NAME.json in the manifest directories, in order; a clear
// error naming the nearest name when there is none.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <unistd.h>

#include "cli/commands.hpp"

namespace rsoi::framework::cli {
namespace {

namespace fs = std::filesystem;

class ResolveManifestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(::testing::TempDir()) / ("rsoi_resolve_manifest_" + std::to_string(getpid()) + "_" +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    for (const char* f : {"source/palpation.json", "source/hello.json", "share/palpation.json",
                          "share/virtual_fixture.json", "share/notes.txt"}) {
      fs::create_directories((root_ / f).parent_path());
      std::ofstream(root_ / f) << "{}";
    }
  }
  void TearDown() override { fs::remove_all(root_); }
  std::vector<fs::path> Dirs() const { return {root_ / "source", root_ / "absent", root_ / "share"}; }
  fs::path root_;
};

TEST_F(ResolveManifestTest, ABareNameIsFoundInTheFirstDirectoryThatHasIt) {
  std::ostringstream err;
  EXPECT_EQ(ResolveManifest("palpation", Dirs(), err), (root_ / "source/palpation.json").string());
  EXPECT_EQ(ResolveManifest("virtual_fixture", Dirs(), err), (root_ / "share/virtual_fixture.json").string());
  EXPECT_EQ(ResolveManifest("hello.json", Dirs(), err), (root_ / "source/hello.json").string());
  EXPECT_EQ(err.str(), "");
}

TEST_F(ResolveManifestTest, AFileOrAPathIsTakenAsItIs) {
  std::ostringstream err;
  const std::string file = (root_ / "share/palpation.json").string();
  EXPECT_EQ(ResolveManifest(file, Dirs(), err), file);
  // The reader reports a missing path ("no such file"); a name lookup would only confuse.
  EXPECT_EQ(ResolveManifest("manifests/nope.json", Dirs(), err), "manifests/nope.json");
  EXPECT_EQ(err.str(), "");
}

TEST_F(ResolveManifestTest, AnUnknownNameNamesTheNearestAndEveryNameFound) {
  std::ostringstream err;
  EXPECT_EQ(ResolveManifest("palpaton", Dirs(), err), std::nullopt);
  EXPECT_EQ(err.str(),
            "palpaton: no such file, and no manifest of that name (did you mean \"palpation\"?); "
            "manifests by name: \"hello\", \"palpation\", \"virtual_fixture\" (searched " +
                (root_ / "source").string() + ", " + (root_ / "absent").string() + ", " + (root_ / "share").string() +
                ")\n");
}

TEST_F(ResolveManifestTest, WithNoManifestsAnywhereSaysSo) {
  std::ostringstream err;
  EXPECT_EQ(ResolveManifest("palpation", {root_ / "absent"}, err), std::nullopt);
  EXPECT_EQ(err.str(), "palpation: no such file, and no manifest of that name; none found (searched " +
                           (root_ / "absent").string() + ")\n");
}

}  // namespace
}  // namespace rsoi::framework::cli
