#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "harness.hpp"

namespace rsoi {
namespace {

using nlohmann::json;

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class CsvSinkTest : public ::testing::Test {
 protected:
  testing::DeploymentHarness h_{{RSOI_PLUGIN_DIR}, testing::CurrentTestName()};
};

TEST_F(CsvSinkTest, RecordsEveryQueuedSampleWithTheTypesColumns) {
  json m = testing::DeploymentHarness::Manifest(0.003);
  m["instances"] = {
      {{"id", "s"}, {"plugin", "signal_source"}, {"config", {{"shape", "ramp"}, {"amplitude", {1000, 0, 0}}}}},
      {{"id", "rec"}, {"plugin", "csv_sink"}, {"config", {{"file", "w.csv"}}}}};
  m["connections"] = {{{"from", "s.wrench"}, {"to", "rec.in"}, {"policy", "queue"}, {"depth", 4}}};
  auto& d = h_.Create(m);
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  EXPECT_EQ(Slurp(h_.output_dir() + "/w.csv"),
            "stamp_s,seq,frame_id,force.x,force.y,force.z,torque.x,torque.y,torque.z\n"
            "0.000000000,1,\"world\",0,0,0,0,0,0\n"
            "0.001000000,2,\"world\",1,0,0,0,0,0\n"
            "0.002000000,3,\"world\",2,0,0,0,0,0\n");
}

TEST_F(CsvSinkTest, EveryNthSampleAndDefaultFileName) {
  json m = testing::DeploymentHarness::Manifest(0.01);
  m["instances"] = {{{"id", "s"}, {"plugin", "signal_source"}},
                    {{"id", "rec"}, {"plugin", "csv_sink"}, {"config", {{"every", 5}}}}};
  m["connections"] = {{{"from", "s.vector3"}, {"to", "rec.in"}}};
  auto& d = h_.Create(m);
  ASSERT_EQ(d.Run(), framework::ExitCode::kOk);
  const std::string csv = Slurp(h_.output_dir() + "/rec.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3) << csv;  // header + samples 1 and 6
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "stamp_s,seq,frame_id,value.x,value.y,value.z");
}

TEST_F(CsvSinkTest, AnUnwritableFileFailsAtConfigureWithThePath) {
  json m = testing::DeploymentHarness::Manifest(0.01);
  m["instances"] = {{{"id", "s"}, {"plugin", "signal_source"}},
                    {{"id", "rec"}, {"plugin", "csv_sink"}, {"config", {{"file", "no/such/dir/x.csv"}}}}};
  m["connections"] = {{{"from", "s.vector3"}, {"to", "rec.in"}}};
  auto& d = h_.Create(m);
  EXPECT_EQ(d.Run(), framework::ExitCode::kSetup);
  EXPECT_EQ(d.FindInstance("rec")->stats().last_error,
            "OnConfigure: cannot open " + h_.output_dir() + "/no/such/dir/x.csv: No such file or directory");
}

}  // namespace
}  // namespace rsoi
