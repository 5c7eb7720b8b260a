// The ROS 2 mapping (libraries/ros2) against Foxglove's ROS 2 CDR serializer
// (@foxglove/rosmsg2-serialization through tests/interop/node/ros2_cdr.mjs), for every mapping and
// part, on FillSample values and hand-made edge values:
//  1. what RSOI encodes, Node decodes — with the schema RSOI ships (MsgSchema) and, for the
//     std_msgs / geometry_msgs / sensor_msgs types, with the official Jazzy and Humble definitions
//     of @foxglove/rosmsg-msgs-common — to exactly what the RSOI value means (the expectation
//     functions below say it field by field, written from the ROS message definitions, not from
//     mapping.cpp);
//  2. Node encodes the decoded value back to the very bytes RSOI wrote, and RSOI decodes Node's
//     bytes back to the original value, save what ROS cannot hold;
//  3. the WrenchStamped test vector of the interop research notes, literally.
// All requests go to one node process per batch (a node start costs about 100 ms).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rsoi/msg/all.hpp"
#include "rsoi/msg/inspect.hpp"
#include "rsoi/msg/text.hpp"
#include "rsoi/ros2/mapping.hpp"

namespace rsoi::ros2 {
namespace {

using json = nlohmann::json;
using Bytes = std::vector<std::uint8_t>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- Node ------------------------------------------------------------------------------------

/// Runs ros2_cdr.mjs once on a JSON array of requests and returns its array of results.
json RunNode(const json& requests) {
  const std::filesystem::path in =
      std::filesystem::temp_directory_path() / ("rsoi_ros2_interop_" + std::to_string(::getpid()) + ".json");
  {
    std::ofstream f(in, std::ios::binary);
    f << requests.dump();
    if (!f) throw std::runtime_error("cannot write " + in.string());
  }
  const std::string cmd = std::string("RSOI_NODE_MODULES='") + RSOI_NODE_MODULES + "' '" + RSOI_NODE + "' '" +
                          RSOI_SOURCE_DIR + "/tests/interop/node/ros2_cdr.mjs' < '" + in.string() + "'";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) throw std::runtime_error("popen failed: " + cmd);
  std::string out;
  char buf[65536];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int status = ::pclose(p);
  std::filesystem::remove(in);
  if (status != 0) throw std::runtime_error("ros2_cdr.mjs exited with status " + std::to_string(status));
  json results = json::parse(out);
  if (!results.is_array() || results.size() != requests.size()) {
    throw std::runtime_error("ros2_cdr.mjs gave " + std::to_string(results.size()) + " results for " +
                             std::to_string(requests.size()) + " requests");
  }
  return results;
}

std::string Hex(const Bytes& b) {
  static const char* kDigits = "0123456789abcdef";
  std::string s;
  s.reserve(2 * b.size());
  for (std::uint8_t c : b) s += kDigits[c >> 4], s += kDigits[c & 15];
  return s;
}
Bytes FromHex(const std::string& s) {
  Bytes b(s.size() / 2);
  for (std::size_t i = 0; i < b.size(); ++i)
    b[i] = static_cast<std::uint8_t>(std::stoul(s.substr(2 * i, 2), nullptr, 16));
  return b;
}

// ---- expectations: what a value means as a ROS 2 message, in ros2_cdr.mjs's JSON ---------------

/// A float64 as ros2_cdr.mjs prints it (README: NaN and the infinities as strings, -0 as "-0").
json F(double x) {
  if (std::isnan(x)) return "NaN";
  if (std::isinf(x)) return x > 0 ? "Infinity" : "-Infinity";
  if (x == 0 && std::signbit(x)) return "-0";
  return x;
}
json F32(float x) { return F(static_cast<double>(x)); }
template <class C>
json Doubles(const C& c) {
  json a = json::array();
  for (double x : c) a.push_back(F(x));
  return a;
}
json Strings(const std::vector<std::string>& v) {
  json a = json::array();
  for (const auto& s : v) a.push_back(s);
  return a;
}
json Octets(const std::uint8_t* p, std::size_t n) {
  json a = json::array();
  for (std::size_t i = 0; i < n; ++i) a.push_back(p[i]);
  return a;
}

/// builtin_interfaces/Time of a runtime stamp: seconds rounded down, nanoseconds in [0, 1e9).
json Stamp(TimeNs ns) {
  std::int64_t sec = ns / 1'000'000'000, nsec = ns % 1'000'000'000;
  if (nsec < 0) nsec += 1'000'000'000, --sec;
  EXPECT_GE(sec, std::numeric_limits<std::int32_t>::min());
  EXPECT_LE(sec, std::numeric_limits<std::int32_t>::max());
  const RosTime t = ToRosTime(ns);  // the mapping's own conversion agrees
  EXPECT_EQ(t.sec, sec);
  EXPECT_EQ(t.nanosec, nsec);
  return {{"sec", sec}, {"nanosec", nsec}};
}
json HeaderJson(const msg::Header& h) { return {{"stamp", Stamp(h.stamp_ns)}, {"frame_id", h.frame_id}}; }
template <class V>
json Xyz(const V& v) {
  return {{"x", F(v.x())}, {"y", F(v.y())}, {"z", F(v.z())}};
}
json Quat(const Eigen::Quaterniond& q) { return {{"x", F(q.x())}, {"y", F(q.y())}, {"z", F(q.z())}, {"w", F(q.w())}}; }

template <class T>
struct Ros;

template <>
struct Ros<msg::Vector3> {
  static json Expect(const msg::Vector3& v, std::size_t) {
    return {{"header", HeaderJson(v.header)}, {"vector", Xyz(v.value)}};
  }
};
template <>
struct Ros<msg::Pose> {
  static json Expect(const msg::Pose& v, std::size_t) {
    return {{"header", HeaderJson(v.header)},
            {"pose", {{"position", Xyz(v.position)}, {"orientation", Quat(v.orientation)}}}};
  }
};
template <>
struct Ros<msg::Twist> {
  static json Expect(const msg::Twist& v, std::size_t) {
    return {{"header", HeaderJson(v.header)}, {"twist", {{"linear", Xyz(v.linear)}, {"angular", Xyz(v.angular)}}}};
  }
};
template <>
struct Ros<msg::Wrench> {
  static json Expect(const msg::Wrench& v, std::size_t) {
    return {{"header", HeaderJson(v.header)}, {"wrench", {{"force", Xyz(v.force)}, {"torque", Xyz(v.torque)}}}};
  }
};
template <>
struct Ros<msg::Transform> {
  static json Expect(const msg::Transform& v, std::size_t) {
    return {{"header", HeaderJson(v.header)},
            {"child_frame_id", v.child_frame_id},
            {"transform", {{"translation", Xyz(v.translation)}, {"rotation", Quat(v.rotation)}}}};
  }
};
template <>
struct Ros<msg::JointState> {
  static json Expect(const msg::JointState& v, std::size_t) {
    return {{"header", HeaderJson(v.header)},
            {"name", Strings(v.name)},
            {"position", Doubles(v.position)},
            {"velocity", Doubles(v.velocity)},
            {"effort", Doubles(v.effort)}};
  }
};
template <>
struct Ros<msg::OperatingState> {
  static json Expect(const msg::OperatingState& v, std::size_t) {
    // crtk_msgs/OperatingState.state: CRTK's upper-case names.
    static const char* kNames[] = {"DISABLED", "ENABLED", "PAUSED", "FAULT"};
    return {{"header", HeaderJson(v.header)},
            {"state", kNames[static_cast<int>(v.state)]},
            {"is_homed", v.is_homed},
            {"is_busy", v.is_busy}};
  }
};
template <>
struct Ros<msg::StateCommand> {
  static json Expect(const msg::StateCommand& v, std::size_t) {
    // crtk_msgs/StringStamped, whose field is named "string": CRTK's lower-case commands.
    static const char* kNames[] = {"enable", "disable", "pause", "resume"};
    return {{"header", HeaderJson(v.header)}, {"string", kNames[static_cast<int>(v.command)]}};
  }
};
template <>
struct Ros<msg::Float64Array> {
  static json Expect(const msg::Float64Array& v, std::size_t) {
    // std_msgs/MultiArrayLayout, row-major: dim[i].stride = the product of sizes i and later.
    json dims = json::array();
    for (std::size_t i = 0; i < v.shape.size(); ++i) {
      std::uint64_t stride = 1;
      for (std::size_t j = i; j < v.shape.size(); ++j) stride *= v.shape[j];
      dims.push_back({{"label", i == 0   ? "rows"
                                : i == 1 ? "cols"
                                         : "dim" + std::to_string(i)},
                      {"size", v.shape[i]},
                      {"stride", stride}});
    }
    return {{"layout", {{"dim", dims}, {"data_offset", 0}}}, {"data", Doubles(v.data)}};
  }
};
template <>
struct Ros<msg::ContactEvent> {
  static json Expect(const msg::ContactEvent& v, std::size_t) {
    return {{"header", HeaderJson(v.header)},
            {"in_contact", v.in_contact},
            {"location", Xyz(v.location)},
            {"normal_force", F(v.normal_force)}};
  }
};
template <>
struct Ros<msg::TissueEstimate> {
  static json Expect(const msg::TissueEstimate& v, std::size_t) {
    return {{"header", HeaderJson(v.header)},
            {"model", v.model},
            {"parameter_names", Strings(v.parameter_names)},
            {"parameters", Doubles(v.parameters)},
            {"stiffness", F(v.stiffness)},
            {"stiffness_index", F(v.stiffness_index)},
            {"converged", v.converged},
            {"residual", F(v.residual)},
            {"in_contact", v.in_contact},
            {"contact_location", Xyz(v.contact_location)}};
  }
};
template <>
struct Ros<msg::ModeCommand> {
  static json Expect(const msg::ModeCommand& v, std::size_t) {
    return {{"header", HeaderJson(v.header)}, {"mode", v.mode}, {"request_id", std::to_string(v.request_id)}};
  }
};
template <>
struct Ros<msg::ModeAck> {
  static json Expect(const msg::ModeAck& v, std::size_t) {
    return {{"header", HeaderJson(v.header)},
            {"request_id", std::to_string(v.request_id)},
            {"mode", v.mode},
            {"previous_mode", v.previous_mode},
            {"success", v.success},
            {"message", v.message},
            {"activated", Strings(v.activated)},
            {"deactivated", Strings(v.deactivated)}};
  }
};
template <>
struct Ros<msg::Polygon2D> {
  static json Expect(const msg::Polygon2D& v, std::size_t) {
    // geometry_msgs/Point32: float32, z = 0.
    json points = json::array();
    for (const auto& p : v.points) {
      points.push_back({{"x", F32(static_cast<float>(p.x()))}, {"y", F32(static_cast<float>(p.y()))}, {"z", 0.0}});
    }
    return {{"header", HeaderJson(v.header)}, {"polygon", {{"points", points}}}};
  }
};

json ImageJson(const msg::Image& v, const msg::Header& header) {
  const std::size_t n = v.data ? v.data->size() : 0;
  return {{"header", HeaderJson(header)},
          {"height", v.height},
          {"width", v.width},
          {"encoding", v.encoding},
          {"is_bigendian", 0},
          {"step", v.stride},
          {"data", Octets(n ? v.data->data() : nullptr, n)}};
}
template <>
struct Ros<msg::Image> {
  static json Expect(const msg::Image& v, std::size_t) { return ImageJson(v, v.header); }
};
template <>
struct Ros<msg::StereoImage> {
  // Part 0 the left eye, part 1 the right, each with the pair's stamp and its own frame id when set.
  static json Expect(const msg::StereoImage& v, std::size_t part) {
    const msg::Image& eye = part == 0 ? v.left : v.right;
    msg::Header h = v.header;
    if (!eye.header.frame_id.empty()) h.frame_id = eye.header.frame_id;
    return ImageJson(eye, h);
  }
};

/// The right camera's P[3]: -fx * baseline, or the nearest of the doubles up to 4 ulps away from it
/// for which -P[3] / fx is the baseline exactly (mapping.hpp's promise); 0 without a focal length.
double RightP3(double fx, double baseline) {
  if (fx == 0) return 0.0;
  const double tx = -fx * baseline;
  double up = tx, down = tx;
  for (int i = 0; i < 4; ++i) {
    if (-up / fx == baseline) return up;
    if (-down / fx == baseline) return down;
    up = std::nextafter(up, kInf);
    down = std::nextafter(down, -kInf);
  }
  return tx;
}
template <>
struct Ros<msg::CameraInfo> {
  static json Expect(const msg::CameraInfo& v, std::size_t part) {
    std::array<double, 12> p = v.p;
    if (part == 1) p[3] = RightP3(p[0], v.baseline_m);
    return {{"header", HeaderJson(v.header)},
            {"height", v.height},
            {"width", v.width},
            {"distortion_model", v.distortion_model},
            {"d", Doubles(v.d)},
            {"k", Doubles(v.k)},
            {"r", Doubles(v.r)},
            {"p", Doubles(p)},
            {"binning_x", 0},
            {"binning_y", 0},
            {"roi", {{"x_offset", 0}, {"y_offset", 0}, {"height", 0}, {"width", 0}, {"do_rectify", false}}}};
  }
};

template <class T>
void AppendLe(Bytes& out, T v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
  out.insert(out.end(), p, p + sizeof(T));
}
template <>
struct Ros<msg::PointCloud> {
  // sensor_msgs/PointCloud2, one row, FLOAT32 x y z, then when every point has them FLOAT32
  // normal_x normal_y normal_z, FLOAT32 rgb (0x00RRGGBB, PCL's packing), INT32 row col.
  static json Expect(const msg::PointCloud& v, std::size_t) {
    static const msg::PointCloudData kNone;
    const msg::PointCloudData& d = v.data ? *v.data : kNone;
    const std::size_t n = d.size();
    const bool normals = n > 0 && d.normals.size() == n, rgb = n > 0 && d.rgb.size() == n,
               pixels = n > 0 && d.row.size() == n && d.col.size() == n;
    json fields = json::array();
    std::uint32_t step = 0;
    auto field = [&](const char* name, int datatype) {
      fields.push_back({{"name", name}, {"offset", step}, {"datatype", datatype}, {"count", 1}});
      step += 4;
    };
    field("x", 7), field("y", 7), field("z", 7);
    if (normals) field("normal_x", 7), field("normal_y", 7), field("normal_z", 7);
    if (rgb) field("rgb", 7);
    if (pixels) field("row", 5), field("col", 5);
    Bytes data;
    bool dense = true;
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) AppendLe(data, d.xyz[i][k]), dense = dense && std::isfinite(d.xyz[i][k]);
      if (normals) {
        for (int k = 0; k < 3; ++k) AppendLe(data, d.normals[i][k]);
      }
      if (rgb) AppendLe(data, (std::uint32_t{d.rgb[i][0]} << 16) | (std::uint32_t{d.rgb[i][1]} << 8) | d.rgb[i][2]);
      if (pixels) AppendLe(data, d.row[i]), AppendLe(data, d.col[i]);
    }
    return {{"header", HeaderJson(v.header)},
            {"height", 1},
            {"width", n},
            {"fields", fields},
            {"is_bigendian", false},
            {"point_step", step},
            {"row_step", step * n},
            {"data", Octets(data.data(), data.size())},
            {"is_dense", dense}};
  }
};

// ---- what survives a ROS round trip ----------------------------------------------------------

template <class T>
void Canonical(T& v) {
  v.header.seq = 0;  // ROS 2 has no Header.seq
  if constexpr (std::is_same_v<T, msg::Float64Array>) {
    v.header = {};  // std_msgs/Float64MultiArray has no header
  } else if constexpr (std::is_same_v<T, msg::Polygon2D>) {
    for (auto& p : v.points) {
      volatile float x = static_cast<float>(p.x()), y = static_cast<float>(p.y());
      p = {x, y};
    }
  } else if constexpr (std::is_same_v<T, msg::CameraInfo>) {
    v.baseline_m = v.p[0] != 0 ? -RightP3(v.p[0], v.baseline_m) / v.p[0] : 0.0;
  } else if constexpr (std::is_same_v<T, msg::StereoImage>) {
    // Each eye's header is the pair's stamp and its own frame (the pair's when unset); the pair's
    // frame comes back as the left eye's.
    for (msg::Image* eye : {&v.left, &v.right}) {
      eye->header = {v.header.stamp_ns, eye->header.frame_id.empty() ? v.header.frame_id : eye->header.frame_id, 0};
    }
    v.header.frame_id = v.left.header.frame_id;
  } else if constexpr (std::is_same_v<T, msg::PointCloud>) {
    if (v.data) {  // optional arrays go only when every point has them
      auto d = std::make_shared<msg::PointCloudData>(*v.data);
      const std::size_t n = d->size();
      if (d->normals.size() != n) d->normals.clear();
      if (d->rgb.size() != n) d->rgb.clear();
      if (d->row.size() != n || d->col.size() != n) d->row.clear(), d->col.clear();
      v.data = d;
    }
  }
}

// ---- samples ---------------------------------------------------------------------------------

struct Sample {
  const TypeOps* type = nullptr;
  const Mapping* mapping = nullptr;
  std::string label;
  std::shared_ptr<void> value;
  std::shared_ptr<void> canonical;  // what RSOI reads back from a ROS peer
  json (*expect)(const void* value, std::size_t part) = nullptr;
  std::vector<Bytes> parts;  // what RSOI writes, per part
  bool ascii = true;         // no string holds a non-ASCII character
};

std::string Json(const TypeOps& type, const void* v) {
  std::string s;
  msg::AppendJson(type, v, s, {.payloads = true});
  return s;
}

template <class T>
Sample Make(std::string label, const T& v) {
  Sample s;
  s.type = &TypeOpsOf<T>();
  s.mapping = FindMapping(T::kTypeName, T::kTypeVersion);
  s.label = std::string(T::kTypeName) + " " + label;
  s.value = std::make_shared<T>(v);
  auto c = std::make_shared<T>(v);
  Canonical(*c);
  s.canonical = c;
  s.expect = [](const void* value, std::size_t part) { return Ros<T>::Expect(*static_cast<const T*>(value), part); };
  const std::string text = Json(*s.type, &v);  // pixels and points in base64
  s.ascii = std::none_of(text.begin(), text.end(), [](char ch) { return static_cast<unsigned char>(ch) >= 0x80; });
  return s;
}

msg::Header H(TimeNs stamp, std::string frame, std::uint64_t seq = 7) { return {stamp, std::move(frame), seq}; }
// Edge stamps: the extremes builtin_interfaces/Time holds, negative ones (sec < 0, nanosec > 0).
constexpr TimeNs kMaxStamp = std::int64_t{std::numeric_limits<std::int32_t>::max()} * 1'000'000'000 + 999'999'999;
constexpr TimeNs kMinStamp = std::int64_t{std::numeric_limits<std::int32_t>::min()} * 1'000'000'000;
const std::string kUtf8 = "wörld/カメラ_😀";

std::shared_ptr<const std::vector<std::uint8_t>> Pixels(std::size_t n, int seed) {
  std::vector<std::uint8_t> px(n);
  for (std::size_t i = 0; i < n; ++i) px[i] = static_cast<std::uint8_t>(i * 31 + seed);
  return std::make_shared<const std::vector<std::uint8_t>>(std::move(px));
}
msg::Image MakeImage(msg::Header h, std::uint32_t width, std::uint32_t height, std::uint32_t stride,
                     std::string encoding, int seed) {
  msg::Image i;
  i.header = std::move(h);
  i.width = width, i.height = height, i.stride = stride, i.encoding = std::move(encoding);
  if (stride * height > 0) i.data = Pixels(std::size_t{stride} * height, seed);
  return i;
}

/// FillSample's value with what a field list cannot say: pixel buffers of stride x height bytes.
template <class T>
void Complete(T& v) {
  if constexpr (std::is_same_v<T, msg::Image>) {
    v.stride = std::max(v.stride, v.width);
    v.data = Pixels(std::size_t{v.stride} * v.height, static_cast<int>(v.width));
  } else if constexpr (std::is_same_v<T, msg::StereoImage>) {
    Complete(v.left), Complete(v.right);
  }
}

template <class... T>
void AddFilled(msg::TypeList<T...>, std::vector<Sample>& out) {
  auto one = [&]<class U>(U*) {
    for (std::uint64_t k : {0u, 1u, 150u}) {
      U v;
      EXPECT_TRUE(msg::FillSample(TypeOpsOf<U>(), &v, k, 1'500'000'000 + static_cast<TimeNs>(k)));
      Complete(v);
      out.push_back(Make("FillSample " + std::to_string(k), v));
    }
  };
  (one(static_cast<T*>(nullptr)), ...);
}

/// Adds a value, and when its header's frame is the UTF-8 one also its twin with an ASCII frame:
/// Foxglove's writer mangles non-ASCII strings (see the test at the end), so only the twin goes
/// through Node's encoder.
template <class T>
void Add(std::vector<Sample>& out, std::string label, const T& v) {
  out.push_back(Make(label, v));
  if (v.header.frame_id == kUtf8) {
    T twin = v;
    twin.header.frame_id = "frame";
    out.push_back(Make(label + " (ASCII frame)", twin));
  }
}

std::vector<Sample> EdgeSamples() {
  std::vector<Sample> out;
  {
    msg::Vector3 v;
    Add(out, "zero, stamp 0, empty frame", v);
    v.header = H(-1, kUtf8), v.value = {kNaN, kInf, -kInf};
    Add(out, "NaN/inf, stamp -1 ns, UTF-8 frame", v);
    v.header = H(kMaxStamp, "base"),
    v.value = {-0.0, std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::max()};
    Add(out, "-0/denormal/max, the largest ROS stamp", v);
  }
  {
    msg::Pose v;
    v.header = H(kMinStamp, "world");
    v.position = {1e300, -1e-300, 0.1};
    v.orientation = Eigen::Quaterniond(0.5, -0.5, 0.5, -0.5);
    Add(out, "the smallest ROS stamp", v);
    v.header = H(-1'500'000'000'123'456'789, "");
    v.orientation = Eigen::Quaterniond(kNaN, 2, 0, -kInf);  // not unit: ROS holds any four doubles
    Add(out, "negative stamp, NaN quaternion", v);
  }
  {
    msg::Twist v;
    v.header = H(1'700'000'000'123'456'789, kUtf8);
    v.linear = {kInf, -1, 1e-310}, v.angular = {kNaN, 0, -0.0};
    Add(out, "inf/NaN", v);
  }
  {
    msg::Wrench v;
    v.header = H(1'000'000'002, "base");
    v.force = {1, 2, 3}, v.torque = {4, 5, 6};
    Add(out, "interop.md test vector", v);
    v.header = H(-999'999'999, "");
    v.force = {kNaN, -kInf, 1e-320}, v.torque = {-0.0, 123456.789, -3.5};
    Add(out, "NaN/inf, stamp -0.999999999 s", v);
  }
  {
    msg::Transform v;
    Add(out, "identity, empty frames", v);
    v.header = H(-5, kUtf8), v.child_frame_id = "child/ツール";
    v.translation = {0.1, 0.2, 0.3}, v.rotation = Eigen::Quaterniond(std::sqrt(0.5), 0, 0, std::sqrt(0.5));
    Add(out, "UTF-8 frames", v);
    v.child_frame_id = std::string(300, 'c');
    Add(out, "long child frame", v);
  }
  {
    msg::JointState v;
    Add(out, "empty", v);
    v.header = H(kMaxStamp, kUtf8);
    v.name = {"", "jöint", "j3"}, v.position = {kNaN, -0.0}, v.effort = {kInf};
    Add(out, "unequal lengths, empty name, NaN", v);
    v.name = {"a"}, v.position = {1}, v.velocity = {2}, v.effort = {3};
    Add(out, "one joint", v);
  }
  for (int s = 0; s < 4; ++s) {
    msg::OperatingState v;
    v.header = H(1000 * s - 1500, s % 2 ? kUtf8 : "");
    v.state = static_cast<msg::OperatingState::State>(s);
    v.is_homed = s & 1, v.is_busy = s & 2;
    Add(out, "state " + std::to_string(s), v);
  }
  for (int c = 0; c < 4; ++c) {
    msg::StateCommand v;
    v.header = H(c == 3 ? kMinStamp : c, "arm");
    v.command = static_cast<msg::StateCommand::Command>(c);
    Add(out, "command " + std::to_string(c), v);
  }
  {
    msg::Float64Array v;
    Add(out, "empty", v);
    v.header = H(123, "ignored");  // no header in ROS
    v.shape = {0};
    Add(out, "shape {0}", v);
    v.shape = {6, 7};
    for (int i = 0; i < 42; ++i) v.data.push_back(0.25 * i - 3);
    Add(out, "6 x 7 jacobian", v);
    v.shape = {2, 3, 4};
    v.data.assign(24, 1.5);
    v.data[0] = kNaN, v.data[5] = -kInf, v.data[23] = -0.0;
    Add(out, "2 x 3 x 4 with NaN/inf", v);
    v.shape = {};
    v.data = {1, 2, 3};
    Add(out, "data without shape", v);
  }
  {
    msg::ContactEvent v;
    Add(out, "default", v);
    v.header = H(-7, kUtf8), v.in_contact = true, v.location = {kNaN, 0, 1}, v.normal_force = kInf;
    Add(out, "in contact, NaN/inf", v);
  }
  {
    msg::TissueEstimate v;
    v.model = "";
    Add(out, "empty strings and sequences", v);
    v.header = H(kMaxStamp, kUtf8);
    v.model = "hunt_crossley", v.parameter_names = {"k", "b", "", "ñ"}, v.parameters = {1e3, kNaN, -0.0, 1.5};
    v.stiffness = kInf, v.stiffness_index = -kInf, v.converged = true, v.residual = kNaN, v.in_contact = true;
    v.contact_location = {0.01, -0.02, 0.03};
    Add(out, "NaN/inf, UTF-8", v);
  }
  {
    msg::ModeCommand v;
    Add(out, "default", v);
    v.header = H(-1, kUtf8), v.mode = "palpation/ü", v.request_id = std::numeric_limits<std::uint64_t>::max();
    Add(out, "request id 2^64 - 1", v);
  }
  {
    msg::ModeAck v;
    Add(out, "default", v);
    v.header = H(kMinStamp, "runtime"), v.request_id = std::uint64_t{1} << 63, v.mode = "a", v.previous_mode = "";
    v.success = true, v.message = "ok ✓", v.deactivated = {"x", "", "yz"};
    Add(out, "request id 2^63, empty activated", v);
  }
  {
    msg::Polygon2D v;
    Add(out, "no points", v);
    v.header = H(42, kUtf8);
    v.points = {{0.5, 1.25}, {0.1, 1.0 / 3}, {-1e30, 3e38}, {kNaN, -kInf}};
    Add(out, "float-rounded, NaN/inf", v);
  }
  {
    Add(out, "empty (no pixels)", msg::Image{});
    Add(out, "rgb8 3 x 5, odd stride 9", MakeImage(H(-3, kUtf8), 3, 5, 9, "rgb8", 1));
    Add(out, "mono8 7 x 3, padded rows of 8", MakeImage(H(kMaxStamp, "cam"), 7, 3, 8, "mono8", 2));
    Add(out, "mono16 1 x 1", MakeImage(H(1, ""), 1, 1, 2, "mono16", 3));
    Add(out, "32FC1 5 x 2", MakeImage(H(kMinStamp, "depth"), 5, 2, 20, "32FC1", 4));
    Add(out, "bgr8 1 x 11", MakeImage(H(9, "cam"), 1, 11, 3, "bgr8", 5));
  }
  {
    msg::StereoImage v;
    Add(out, "empty", v);
    v.header = H(1'700'000'000'000'000'001, "stereo", 3);
    v.left = MakeImage(H(5, "left_cam", 1), 3, 2, 9, "rgb8", 6);
    v.right = MakeImage(H(6, "", 2), 5, 1, 5, "mono8", 7);
    Add(out, "eyes of different sizes, right without frame", v);
    v.header = H(-2, kUtf8);
    v.left.header.frame_id = "";
    v.right = {};
    Add(out, "left without frame, right empty", v);
  }
  {
    msg::CameraInfo v;
    Add(out, "default (no focal length)", v);
    v.header = H(kMaxStamp, kUtf8), v.width = 641, v.height = 479, v.distortion_model = "";
    v.k = {1400.5, 0, 320.5, 0, 1400.5, 240.25, 0, 0, 1};
    v.p = {1400.5, 0, 320.5, 0, 0, 1400.5, 240.25, 0, 0, 0, 1, 0};
    Add(out, "single camera (baseline 0)", v);
    v.distortion_model = "rational_polynomial", v.d = {0.1, -0.2, 0.001, 0.002, 0.03, 0.4, -0.5, 0.06};
    v.baseline_m = 0.063;
    Add(out, "stereo, baseline 0.063, 8 coefficients", v);
    v.baseline_m = 0.1 + 1e-9;
    Add(out, "stereo, baseline 0.100000001", v);
    v.header = H(-1, "cam"), v.p[0] = 0, v.baseline_m = 0.1;
    Add(out, "baseline without a focal length", v);
    v.p[0] = 800, v.k[4] = kNaN, v.baseline_m = kInf;
    Add(out, "NaN intrinsic, infinite baseline", v);
  }
  {
    msg::PointCloud v;
    Add(out, "no data", v);
    v.header = H(-1, kUtf8);
    v.data = std::make_shared<msg::PointCloudData>();
    Add(out, "0 points", v);
    auto d = std::make_shared<msg::PointCloudData>();
    for (int k = 0; k < 3; ++k) d->xyz.emplace_back(0.1f * static_cast<float>(k), -0.2f, 1e30f * static_cast<float>(k));
    v.header = H(kMaxStamp, "cloud");
    v.data = d;
    Add(out, "xyz", v);
    auto n = std::make_shared<msg::PointCloudData>(*d);
    n->normals.assign(3, Eigen::Vector3f(0, -0.6f, 0.8f));
    v.data = n;
    Add(out, "xyz normals", v);
    auto c = std::make_shared<msg::PointCloudData>(*d);
    c->rgb = {{255, 0, 1}, {2, 254, 3}, {4, 5, 253}};
    v.data = c;
    Add(out, "xyz rgb", v);
    auto p = std::make_shared<msg::PointCloudData>(*d);
    p->row = {0, -1, 479}, p->col = {639, std::numeric_limits<std::int32_t>::min(), 7};
    v.data = p;
    Add(out, "xyz row col", v);
    auto a = std::make_shared<msg::PointCloudData>(*n);
    a->rgb = c->rgb, a->row = p->row, a->col = p->col;
    a->xyz[1] = {std::numeric_limits<float>::quiet_NaN(), 0, -std::numeric_limits<float>::infinity()};
    v.data = a;
    Add(out, "everything, a NaN point (not dense)", v);
    auto partial = std::make_shared<msg::PointCloudData>(*d);
    partial->normals.resize(2), partial->rgb.resize(1), partial->row = {1, 2, 3};  // not for every point: dropped
    v.data = partial;
    Add(out, "optional arrays of the wrong size", v);
  }
  return out;
}

bool HasOfficialDefinition(std::string_view ros_type) {
  return ros_type.starts_with("std_msgs/") || ros_type.starts_with("geometry_msgs/") ||
         ros_type.starts_with("sensor_msgs/");
}

// ---- comparison ------------------------------------------------------------------------------

/// Field-by-field: numbers exactly (as doubles when either side is floating point), the strings
/// "NaN", "Infinity", "-0" as strings. Appends "path: expected X, got Y" for each difference.
void Compare(const json& expected, const json& actual, const std::string& path, std::vector<std::string>& diffs) {
  auto differ = [&] {
    diffs.push_back((path.empty() ? "<root>" : path) + ": expected " + expected.dump() + ", got " + actual.dump());
  };
  if (expected.is_object()) {
    if (!actual.is_object()) return differ();
    for (const auto& [k, v] : expected.items()) {
      if (!actual.contains(k)) {
        diffs.push_back(path + "." + k + ": missing");
        continue;
      }
      Compare(v, actual.at(k), path + "." + k, diffs);
    }
    for (const auto& [k, v] : actual.items()) {
      if (!expected.contains(k)) diffs.push_back(path + "." + k + ": unexpected field");
    }
  } else if (expected.is_array()) {
    if (!actual.is_array() || actual.size() != expected.size()) return differ();
    for (std::size_t i = 0; i < expected.size(); ++i) {
      Compare(expected[i], actual[i], path + "[" + std::to_string(i) + "]", diffs);
    }
  } else if (expected.is_number()) {
    if (!actual.is_number()) return differ();
    if (expected.is_number_float() || actual.is_number_float()) {
      if (expected.get<double>() != actual.get<double>()) differ();
    } else if (expected != actual) {
      differ();
    }
  } else if (expected != actual) {
    differ();
  }
}

// ---- the run: every sample and part through Node, twice --------------------------------------

struct Decoding {
  std::size_t sample, part;
  std::string how;  // "RSOI schema", "ros2jazzy", "ros2humble"
  json request;
  json result;
};

class Ros2Interop : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    samples_ = new std::vector<Sample>();
    decodings_ = new std::vector<Decoding>();
    encodings_ = new std::vector<json>();
    AddFilled(msg::StandardTypeList{}, *samples_);
    for (Sample& s : EdgeSamples()) samples_->push_back(std::move(s));
    for (std::size_t i = 0; i < samples_->size(); ++i) {
      Sample& s = (*samples_)[i];
      for (std::size_t part = 0; part < s.mapping->parts.size(); ++part) {
        Bytes bytes;
        CdrWriter w(bytes);
        s.mapping->encode(s.value.get(), part, 0, w);
        s.parts.push_back(bytes);
        const std::string type(s.mapping->parts[part].type);
        json schema_request = {{"schema_name", type}, {"op", "decode"}, {"hex", Hex(bytes)}};
        schema_request["schema"] = MsgSchema(type);
        decodings_->push_back({i, part, "RSOI schema", schema_request, nullptr});
        if (HasOfficialDefinition(type)) {
          for (const char* distro : {"ros2jazzy", "ros2humble"}) {
            json r = {{"schema_name", type}, {"op", "decode"}, {"hex", Hex(bytes)}, {"distro", distro}};
            decodings_->push_back({i, part, distro, r, nullptr});
          }
        }
      }
    }
    // 1. Node decodes what RSOI wrote.
    json requests = json::array();
    for (const auto& d : *decodings_) requests.push_back(d.request);
    json results = RunNode(requests);
    for (std::size_t i = 0; i < results.size(); ++i) (*decodings_)[i].result = results[i];
    // 2. Node encodes what it decoded, with the same definitions.
    json encode = json::array();
    for (const auto& d : *decodings_) {
      json r = d.request;
      r.erase("hex");
      r["op"] = "encode";
      r["value"] = d.result.value("value", json());
      encode.push_back(r);
    }
    *encodings_ = RunNode(encode);
  }
  static void TearDownTestSuite() {
    delete samples_;
    delete decodings_;
    delete encodings_;
  }
  /// Node's encoder writes non-ASCII strings wrongly (FoxglovesWriterCountsUtf16UnitsNotUtf8Bytes).
  static bool NodeCanEncode(const Decoding& d) { return (*samples_)[d.sample].ascii; }
  static std::string Where(const Decoding& d) {
    const Sample& s = (*samples_)[d.sample];
    return s.label + ", part " + std::to_string(d.part) + " (" + std::string(s.mapping->parts[d.part].type) + ", " +
           d.how + ")";
  }

  static std::vector<Sample>* samples_;
  static std::vector<Decoding>* decodings_;
  static std::vector<json>* encodings_;  // one per decoding
};
std::vector<Sample>* Ros2Interop::samples_ = nullptr;
std::vector<Decoding>* Ros2Interop::decodings_ = nullptr;
std::vector<json>* Ros2Interop::encodings_ = nullptr;

TEST_F(Ros2Interop, EveryMappingAndPartIsCheckedWithEveryDefinition) {
  std::map<std::string, std::set<std::string>> seen;  // "rsoi type part" -> definitions used
  std::map<std::string, int> values;
  for (const auto& d : *decodings_) {
    const Sample& s = (*samples_)[d.sample];
    seen[std::string(s.mapping->rsoi_type) + " part " + std::to_string(d.part)].insert(d.how);
    if (d.part == 0 && d.how == "RSOI schema") ++values[std::string(s.mapping->rsoi_type)];
  }
  std::size_t parts = 0;
  for (const Mapping& m : Mappings()) {
    EXPECT_GE(values[std::string(m.rsoi_type)], 5) << m.rsoi_type;
    for (std::size_t part = 0; part < m.parts.size(); ++part, ++parts) {
      const auto& how = seen[std::string(m.rsoi_type) + " part " + std::to_string(part)];
      EXPECT_TRUE(how.contains("RSOI schema")) << m.rsoi_type << " part " << part;
      if (HasOfficialDefinition(m.parts[part].type)) {
        EXPECT_TRUE(how.contains("ros2jazzy") && how.contains("ros2humble")) << m.rsoi_type << " part " << part;
      }
    }
  }
  EXPECT_EQ(seen.size(), parts);
  EXPECT_EQ(Mappings().size(), msg::StandardTypes().size());
  std::cout << "[ compared ] " << Mappings().size() << " types, " << parts << " parts, " << samples_->size()
            << " values (" << std::count_if(samples_->begin(), samples_->end(), [](const Sample& s) { return s.ascii; })
            << " without non-ASCII text, which Node re-encodes), " << decodings_->size() << " decodings\n";
}

TEST_F(Ros2Interop, NodeDecodesWhatRsoiWritesToWhatTheValueMeans) {
  for (const auto& d : *decodings_) {
    SCOPED_TRACE(Where(d));
    ASSERT_TRUE(d.result.contains("value")) << d.result.dump();
    EXPECT_FALSE(d.result.contains("trailing_bytes")) << d.result.dump();
    const Sample& s = (*samples_)[d.sample];
    std::vector<std::string> diffs;
    Compare(s.expect(s.value.get(), d.part), d.result["value"], "", diffs);
    std::string all;
    for (std::size_t i = 0; i < diffs.size() && i < 12; ++i) all += "\n  " + diffs[i];
    EXPECT_TRUE(diffs.empty()) << diffs.size() << " differences:" << all;
  }
}

TEST_F(Ros2Interop, NodeEncodesTheDecodedValueToTheBytesRsoiWrote) {
  std::size_t compared = 0;
  for (std::size_t i = 0; i < decodings_->size(); ++i) {
    const Decoding& d = (*decodings_)[i];
    if (!NodeCanEncode(d)) continue;
    ++compared;
    SCOPED_TRACE(Where(d));
    const json& e = (*encodings_)[i];
    ASSERT_TRUE(e.contains("hex")) << e.dump();
    EXPECT_EQ(e["hex"].get<std::string>(), Hex((*samples_)[d.sample].parts[d.part]));
  }
  EXPECT_GT(compared, decodings_->size() * 3 / 4);
}

TEST_F(Ros2Interop, RsoiReadsNodesBytesBackToTheValue) {
  // Node's bytes with RSOI's schema, every part of a value into one value.
  std::map<std::size_t, std::vector<std::size_t>> by_sample;  // sample -> decoding per part
  for (std::size_t i = 0; i < decodings_->size(); ++i) {
    const Decoding& d = (*decodings_)[i];
    if (d.how == "RSOI schema" && NodeCanEncode(d)) by_sample[d.sample].push_back(i);
  }
  ASSERT_GT(by_sample.size(), samples_->size() * 3 / 4);
  for (const auto& [index, decodings] : by_sample) {
    const Sample& s = (*samples_)[index];
    SCOPED_TRACE(s.label);
    ASSERT_EQ(decodings.size(), s.mapping->parts.size());
    void* back = s.type->create();
    for (std::size_t i : decodings) {
      const json& e = (*encodings_)[i];
      ASSERT_TRUE(e.contains("hex")) << e.dump();
      const Bytes bytes = FromHex(e["hex"].get<std::string>());
      CdrReader r(bytes.data(), bytes.size());
      ASSERT_NO_THROW(s.mapping->decode(r, (*decodings_)[i].part, 0, back));
      EXPECT_EQ(r.remaining(), 0u) << "part " << (*decodings_)[i].part;
    }
    const void* want = s.canonical.get();
    if (msg::AllFinite(*s.type, want)) {
      EXPECT_TRUE(msg::Equal(*s.type, want, back)) << Json(*s.type, want) << "\n" << Json(*s.type, back);
    } else {
      // Equal says NaN != NaN: compare the JSON text (non-finite as null) and RSOI's bytes of
      // every part (which hold each double bit for bit) instead.
      EXPECT_EQ(Json(*s.type, want), Json(*s.type, back));
      for (std::size_t part = 0; part < s.mapping->parts.size(); ++part) {
        Bytes a, b;
        CdrWriter wa(a), wb(b);
        s.mapping->encode(want, part, 0, wa);
        s.mapping->encode(back, part, 0, wb);
        EXPECT_EQ(Hex(a), Hex(b)) << "part " << part;
      }
    }
    s.type->destroy(back);
  }
}

TEST(Ros2InteropVector, WrenchStampedOfTheResearchNotesIsTheSameInRsoiAndNode) {
  // /work/shared/research/interop.md §1, checked there with MessageWriter: stamp 1 s 2 ns, frame
  // "base", force (1, 2, 3), torque (4, 5, 6) is these 76 bytes.
  const std::string vector =
      "00010000"
      "01000000"
      "02000000"
      "05000000"
      "62617365"
      "00000000000000"
      "00"
      "000000000000f03f"
      "0000000000000040"
      "0000000000000840"
      "0000000000001040"
      "0000000000001440"
      "0000000000001840";
  ASSERT_EQ(vector.size(), 2u * 76);
  msg::Wrench w;
  w.header = {1'000'000'002, "base", 0};
  w.force = {1, 2, 3}, w.torque = {4, 5, 6};
  Bytes bytes;
  CdrWriter cw(bytes);
  Encode(w, cw);
  EXPECT_EQ(Hex(bytes), vector);
  msg::Wrench back;
  Decode(FromHex(vector), back);
  EXPECT_TRUE(msg::Equal(w, back));

  const json value = json::parse(R"({"header": {"stamp": {"sec": 1, "nanosec": 2}, "frame_id": "base"},
      "wrench": {"force": {"x": 1, "y": 2, "z": 3}, "torque": {"x": 4, "y": 5, "z": 6}}})");
  const std::string type = "geometry_msgs/msg/WrenchStamped";
  json requests = json::array();
  for (const bool official : {false, true}) {
    json enc = {{"schema_name", type}, {"op", "encode"}, {"value", value}};
    json dec = {{"schema_name", type}, {"op", "decode"}, {"hex", vector}};
    if (!official) enc["schema"] = dec["schema"] = MsgSchema(type);
    requests.push_back(enc);
    requests.push_back(dec);
  }
  const json results = RunNode(requests);
  for (std::size_t i = 0; i < results.size(); i += 2) {
    SCOPED_TRACE(i < 2 ? "RSOI schema" : "ros2jazzy");
    EXPECT_EQ(results[i].value("hex", results[i].dump()), vector);
    ASSERT_TRUE(results[i + 1].contains("value")) << results[i + 1].dump();
    std::vector<std::string> diffs;
    Compare(value, results[i + 1]["value"], "", diffs);
    EXPECT_TRUE(diffs.empty()) << (diffs.empty() ? "" : diffs.front());
    EXPECT_FALSE(results[i + 1].contains("trailing_bytes"));
  }
}

TEST(Ros2InteropVector, FoxglovesWriterCountsUtf16UnitsNotUtf8Bytes) {
  // @foxglove/cdr 3.5.0's CdrWriter.string (under @foxglove/rosmsg2-serialization 3.1.0's
  // MessageWriter, which sizes the buffer the same way) takes a string's length from JavaScript's
  // String.length, in UTF-16 code units, and TextEncoder.encodeInto()s the UTF-8 into that many
  // bytes: a non-ASCII string gets a short length and loses its tail. CDR's string length counts
  // bytes (rmw_cyclonedds, RSOI, and Foxglove's own CdrReader, which decodes RSOI's bytes right).
  // When this test fails, Foxglove has fixed it: drop NodeCanEncode.
  const std::string type = "geometry_msgs/msg/Vector3Stamped";
  const json value = json::parse(R"({"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "\u00f6"},
                                     "vector": {"x": 0, "y": 0, "z": 0}})");
  const json results = RunNode(json::array({{{"schema_name", type}, {"op", "encode"}, {"value", value}}}));
  msg::Vector3 v;
  v.header.frame_id = "\xc3\xb6";  // ö
  Bytes bytes;
  CdrWriter w(bytes);
  Encode(v, w);
  EXPECT_EQ(Hex(bytes).substr(24, 14), "03000000c3b600");  // length 3: two bytes and the NUL
  EXPECT_EQ(results[0].value("hex", results[0].dump()).substr(24, 12), "020000000000");  // length 2, no ö
}

}  // namespace
}  // namespace rsoi::ros2
