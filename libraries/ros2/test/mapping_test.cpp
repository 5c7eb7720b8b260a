// Every standard type has a ROS 2 mapping whose schema is complete and whose CDR round-trips the
// value exactly, save what the ROS side cannot hold (mapping.hpp says what).
#include "rsoi/ros2/mapping.hpp"

#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "rsoi/msg/all.hpp"
#include "rsoi/msg/inspect.hpp"
#include "rsoi/msg/text.hpp"

namespace rsoi::ros2 {
namespace {

/// What the ROS side cannot hold, set to what decoding gives back.
void DropWhatRosCannotHold(const TypeOps& type, void* v) {
  const std::string_view name = type.name;
  const Mapping* m = FindMapping(type.name, type.version);
  m->header(v).seq = 0;
  if (name == "rsoi.msg.Float64Array") {
    static_cast<msg::Float64Array*>(v)->header = {};
  } else if (name == "rsoi.msg.Polygon2D") {
    for (auto& p : static_cast<msg::Polygon2D*>(v)->points) {
      // Through a volatile: GCC 12 at -O2 folds the float round trip of an Eigen coefficient away.
      volatile float x = static_cast<float>(p.x()), y = static_cast<float>(p.y());
      p = {x, y};
    }
  } else if (name == "rsoi.msg.CameraInfo") {
    // A baseline -P[3] / fx gives back exactly (see the test below for the others).
    auto& c = *static_cast<msg::CameraInfo*>(v);
    c.p[0] = 1400;
    c.baseline_m = 0.25;
  } else if (name == "rsoi.msg.Image") {
    auto& i = *static_cast<msg::Image*>(v);
    i.width = 4, i.height = 3, i.stride = 12, i.encoding = "rgb8";
    std::vector<std::uint8_t> px(36);
    for (std::size_t k = 0; k < px.size(); ++k) px[k] = static_cast<std::uint8_t>(k * 7);
    i.data = std::make_shared<const std::vector<std::uint8_t>>(px);
  } else if (name == "rsoi.msg.StereoImage") {
    auto& s = *static_cast<msg::StereoImage*>(v);
    for (msg::Image* i : {&s.left, &s.right}) {
      i->header = s.header;
      i->width = 2, i->height = 2, i->stride = 2, i->encoding = "mono8";
      i->data = std::make_shared<const std::vector<std::uint8_t>>(
          std::vector<std::uint8_t>{1, 2, 3, i == &s.left ? std::uint8_t{4} : std::uint8_t{5}});
    }
  } else if (name == "rsoi.msg.PointCloud") {
    auto d = std::make_shared<msg::PointCloudData>();
    for (int k = 0; k < 5; ++k) {
      d->xyz.emplace_back(0.1f * static_cast<float>(k), -0.2f, 0.3f + static_cast<float>(k));
      d->normals.emplace_back(0, 0, 1);
      d->rgb.push_back({static_cast<std::uint8_t>(k), 200, 17});
      d->row.push_back(k);
      d->col.push_back(2 * k);
    }
    static_cast<msg::PointCloud*>(v)->data = d;
  }
}

std::string Json(const TypeOps& type, const void* v) {
  std::string s;
  msg::AppendJson(type, v, s, {.payloads = true});
  return s;
}

TEST(Ros2Mapping, EveryStandardTypeRoundTripsExactly) {
  for (const TypeOps* type : msg::StandardTypes()) {
    SCOPED_TRACE(type->name);
    const Mapping* m = FindMapping(type->name, type->version);
    ASSERT_NE(m, nullptr) << type->name << " has no ROS 2 mapping";
    for (std::uint64_t k : {0u, 1u, 150u}) {
      void* a = type->create();
      void* b = type->create();
      ASSERT_TRUE(msg::FillSample(*type, a, k, 1'500'000'000 + static_cast<TimeNs>(k)));
      DropWhatRosCannotHold(*type, a);
      std::vector<std::uint8_t> bytes;
      CdrWriter w(bytes);
      for (std::size_t part = 0; part < m->parts.size(); ++part) {
        m->encode(a, part, 0, w);
        CdrReader r(bytes.data(), bytes.size());
        m->decode(r, part, 0, b);
        EXPECT_LE(r.remaining(), 7u) << "bytes left over in part " << part;
      }
      EXPECT_TRUE(msg::Equal(*type, a, b)) << Json(*type, a) << "\n" << Json(*type, b);
      type->destroy(a);
      type->destroy(b);
    }
  }
}

TEST(Ros2Mapping, AStereoBaselineComesBackFromTheRightCamerasProjectionToAnUlp) {
  // -P[3] / fx can reach only about nine baselines in ten exactly (the quotients of consecutive
  // doubles step by up to two ulps of the baseline); the rest come back one ulp off.
  int exact = 0, total = 0;
  for (double fx : {400.0, 1400.0, 2000.5, 1234.567}) {
    for (int i = 1; i <= 500; ++i) {
      msg::CameraInfo c;
      c.p[0] = fx;
      c.baseline_m = 0.0001 * i + 1e-7 * fx;
      std::vector<std::uint8_t> bytes;
      CdrWriter w(bytes);
      Encode(c, w, 1);
      msg::CameraInfo back;
      back.p[0] = fx;
      Decode(bytes, back, 1);
      exact += back.baseline_m == c.baseline_m;
      EXPECT_LE(std::abs(back.baseline_m - c.baseline_m), std::nextafter(c.baseline_m, 1.0) - c.baseline_m);
      ++total;
    }
  }
  EXPECT_GT(exact, total * 85 / 100);
}

TEST(Ros2Mapping, SchemasNameEveryDependencyOnceAsFoxgloveResolvesThem) {
  const std::string s = MsgSchema("geometry_msgs/msg/WrenchStamped");
  const std::string sep = "\n" + std::string(80, '=') + "\n";
  EXPECT_EQ(s, "std_msgs/Header header\ngeometry_msgs/Wrench wrench\n" + sep + "MSG: std_msgs/Header\n" +
                   std::string(MsgText("std_msgs/msg/Header")) + sep +
                   "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n" + sep +
                   "MSG: geometry_msgs/Wrench\ngeometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque\n" + sep +
                   "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n");
  // Every mapped part's schema resolves (each dependency is shipped).
  for (const auto& m : Mappings()) {
    for (const auto& p : m.parts) EXPECT_NO_THROW(MsgSchema(p.type)) << p.type;
  }
  EXPECT_THROW(MsgSchema("nav_msgs/msg/Odometry"), std::invalid_argument);
}

TEST(Ros2Mapping, NamesFollowRmwCycloneDds) {
  EXPECT_EQ(DdsTypeName("geometry_msgs/msg/WrenchStamped"), "geometry_msgs::msg::dds_::WrenchStamped_");
  std::size_t part = 9;
  EXPECT_EQ(FindMappingByRosType("sensor_msgs/msg/Image", &part)->rsoi_type, "rsoi.msg.Image");
  EXPECT_EQ(part, 0u);
  EXPECT_EQ(FindMappingByRosType("crtk_msgs/msg/OperatingState")->rsoi_type, "rsoi.msg.OperatingState");
  EXPECT_EQ(FindMapping("rsoi.msg.StereoImage", 1)->parts[1].suffix, "/right");
  EXPECT_EQ(FindMapping("rsoi.msg.Wrench", 2), nullptr);
}

TEST(Ros2Mapping, UnknownCrtkStringsReadAsTheSafeValue) {
  msg::OperatingState s;
  s.state = msg::OperatingState::State::kEnabled;
  std::vector<std::uint8_t> bytes;
  CdrWriter w(bytes);
  Encode(s, w);
  // Patch "ENABLED" into "UNDEFIN" (same length): an unknown state reads as FAULT.
  const std::string enabled = "ENABLED";
  auto it = std::search(bytes.begin(), bytes.end(), enabled.begin(), enabled.end());
  ASSERT_NE(it, bytes.end());
  std::copy_n("UNDEFIN", 7, it);
  msg::OperatingState back;
  Decode(bytes, back);
  EXPECT_EQ(back.state, msg::OperatingState::State::kFault);
}

}  // namespace
}  // namespace rsoi::ros2
