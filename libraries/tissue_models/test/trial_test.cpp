// Trial CSVs: round trip, and every malformed input named by file, line, column and expectation;
// a csv_sink-style recording cut into one trial per contact.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "rsoi/tissue/synthetic.hpp"
#include "rsoi/tissue/trial.hpp"

namespace rsoi::tissue {
namespace {

namespace fs = std::filesystem;

class TrialFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("rsoi_trial_test_" + std::to_string(getpid()) + "_" +
                                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  std::string ErrorOf(const fs::path& file) {
    try {
      (void)ReadTrialCsv(file);
    } catch (const TrialFormatError& e) {
      return e.what();
    }
    return "no error";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(TrialFiles, RoundTripKeepsSamplesRegionAndContact) {
  const Eigen::VectorXd hc = (Eigen::VectorXd(4) << 0.02, 5000.0, 50000.0, 1.5).finished();
  Trial t = SyntheticTrial(ModelId::kHuntCrossley, hc, {.duration = 0.5}, Region::kHard, "one");
  t.contact = Eigen::Vector3d(0.035, 0.001, -0.01);
  WriteTrialCsv(t, dir_ / "one.csv");
  const Trial back = ReadTrialCsv(dir_ / "one.csv");
  EXPECT_EQ(back.name, "one");
  EXPECT_EQ(back.region, Region::kHard);
  ASSERT_TRUE(back.contact);
  EXPECT_NEAR((*back.contact - *t.contact).norm(), 0.0, 1e-12);
  ASSERT_EQ(back.samples.size(), t.samples.size());
  for (std::size_t i = 0; i < t.samples.size(); i += 97) {
    EXPECT_NEAR(back.samples[i].x, t.samples[i].x, 1e-12);
    EXPECT_NEAR(back.samples[i].f, t.samples[i].f, 1e-9);
    EXPECT_NEAR(back.t[i], t.t[i], 1e-12);
  }
}

TEST_F(TrialFiles, ColumnsInAnyOrderOtherColumnsIgnoredRegionOptional) {
  const Trial t = ReadTrialCsv(
      Write("a.csv", "# comment\nf,xddot,note,xdot,x,t\n0.1,0,a,0.01,0.001,0\n0.2,0,b,0.01,0.002,0.001\n"));
  ASSERT_EQ(t.samples.size(), 2u);
  EXPECT_EQ(t.region, Region::kUnknown);
  EXPECT_DOUBLE_EQ(t.samples[1].x, 0.002);
  EXPECT_DOUBLE_EQ(t.samples[1].f, 0.2);
}

TEST_F(TrialFiles, MissingColumnNamesExpectedAndPresentColumns) {
  const fs::path f = Write("b.csv", "t,x,xdot,f\n0,0,0,0\n");
  EXPECT_EQ(ErrorOf(f), f.string() +
                            ":1: missing column \"xddot\"; expected the columns t,x,xdot,xddot,f (optional "
                            "region, contact_x, contact_y, contact_z), got t,x,xdot,f");
}

TEST_F(TrialFiles, BadNumberNamesLineAndColumn) {
  const fs::path f = Write("c.csv", "# trial\nt,x,xdot,xddot,f\n0,0,0,0,0\n0.001,0.0001,abc,0,0.1\n");
  EXPECT_EQ(ErrorOf(f), f.string() + ":4: column 3 (xdot): expected a finite number, got \"abc\"");
  const fs::path g = Write("g.csv", "t,x,xdot,xddot,f\n0,0,0,0,nan\n");
  EXPECT_EQ(ErrorOf(g), g.string() + ":2: column 5 (f): expected a finite number, got \"nan\"");
}

TEST_F(TrialFiles, WrongFieldCountTimeOrderAndRegionAreErrors) {
  const fs::path a = Write("d.csv", "t,x,xdot,xddot,f\n0,0,0,0\n");
  EXPECT_EQ(ErrorOf(a), a.string() + ":2: expected 5 comma-separated fields (as in the header on line 1), got 4");
  const fs::path b = Write("e.csv", "t,x,xdot,xddot,f\n0.002,0,0,0,0\n0.001,0,0,0,0\n");
  EXPECT_EQ(ErrorOf(b), b.string() + ":3: column 1 (t): expected a time after the previous row's 0.002 s, got 0.001");
  const fs::path c = Write("f.csv", "t,x,xdot,xddot,f,region\n0,0,0,0,0,soft\n0.001,0,0,0,0,lump\n");
  EXPECT_EQ(ErrorOf(c), c.string() + ":3: column 6 (region): expected \"soft\" or \"hard\", got \"lump\"");
  const fs::path d = Write("h.csv", "t,x,xdot,xddot,f,region\n0,0,0,0,0,soft\n0.001,0,0,0,0,hard\n");
  EXPECT_EQ(ErrorOf(d),
            d.string() + ":3: column 6 (region): expected the same region on every row (\"soft\" above), got \"hard\"");
  EXPECT_EQ(ErrorOf(dir_ / "absent.csv"), (dir_ / "absent.csv").string() + ": cannot open the file for reading");
  const fs::path e = Write("i.csv", "t,x,xdot,xddot,f\n");
  EXPECT_EQ(ErrorOf(e), e.string() + ": no samples after the header");
}

/// A recording as csv_sink writes it: two contacts (one pressing at 1 mm/s, 300 samples; one
/// flicker of 3 samples), the palpation direction -z.
void WriteRecording(const fs::path& dir, bool drop_force_row) {
  std::ofstream cp(dir / "slave_cp.csv"), cv(dir / "slave_cv.csv"), f(dir / "force.csv"), c(dir / "sensor_contact.csv");
  cp << "stamp_s,seq,frame_id,position.x,position.y,position.z,orientation.x,orientation.y,orientation.z,"
        "orientation.w\n";
  cv << "stamp_s,seq,frame_id,linear.x,linear.y,linear.z,angular.x,angular.y,angular.z\n";
  f << "stamp_s,seq,frame_id,force.x,force.y,force.z,torque.x,torque.y,torque.z\n";
  c << "stamp_s,seq,frame_id,in_contact,location.x,location.y,location.z,normal_force\n";
  for (int i = 1; i <= 1000; ++i) {
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%.9f", i * 1e-3);
    const bool first = i > 100 && i <= 400;
    const bool flicker = i > 600 && i <= 603;
    const double depth = first ? (i - 100) * 1e-6 : 0.0;
    cp << stamp << "," << i << ",slave,0.035,0.001," << -0.01 - depth << ",0,0,0,1\n";
    cv << stamp << "," << i << ",slave,0,0," << (first ? -1e-3 : 0.0) << ",0,0,0\n";
    if (!(drop_force_row && i == 200))
      f << stamp << "," << i << ",slave,0,0," << (first ? 0.1 + 100 * depth : 0.0) << ",0,0,0\n";
    c << stamp << "," << i << ",slave," << (first || flicker ? 1 : 0) << ","
      << (first     ? "0.035,0.001,-0.0101"
          : flicker ? "-0.035,0,-0.01"
                    : "0,0,0")
      << ",0\n";
  }
}

TEST_F(TrialFiles, RecordingIsCutIntoOneTrialPerContact) {
  WriteRecording(dir_, false);
  CutOptions o;
  o.hard_center = Eigen::Vector3d(0.035, 0.0, 0.0);
  o.hard_radius = 0.005;
  const CutResult cut = CutRecording(dir_, o);
  ASSERT_EQ(cut.trials.size(), 1u);
  ASSERT_EQ(cut.skipped.size(), 1u);
  EXPECT_EQ(cut.skipped[0], "contact 2 at 0.601000000 s: 3 samples, fewer than 100");
  const Trial& t = cut.trials[0];
  EXPECT_EQ(t.name, "trial_001_hard");
  EXPECT_EQ(t.region, Region::kHard);
  ASSERT_EQ(t.samples.size(), 300u);
  EXPECT_DOUBLE_EQ(t.samples[0].x, 0.0);
  EXPECT_NEAR(t.samples[299].x, 299e-6, 1e-12);
  EXPECT_NEAR(t.samples[10].xdot, 1e-3, 1e-15);
  EXPECT_NEAR(t.samples[10].xddot, 0.0, 1e-9);
  EXPECT_NEAR(t.samples[299].f, 0.1 + 100 * 300e-6, 1e-12) << "f = -force . direction: the tissue pushes up";
  EXPECT_NEAR(t.t[0], 0.101, 1e-12);
}

TEST_F(TrialFiles, RecordingWithAMissingStampNamesIt) {
  WriteRecording(dir_, true);
  try {
    (void)CutRecording(dir_);
    FAIL();
  } catch (const TrialFormatError& e) {
    EXPECT_EQ(std::string(e.what()), (dir_ / "force.csv").string() + ": no row stamped 0.200000000 s, needed for " +
                                         (dir_ / "sensor_contact.csv").string() + ":201");
  }
}

}  // namespace
}  // namespace rsoi::tissue
