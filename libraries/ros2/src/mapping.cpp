#include "rsoi/ros2/mapping.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "rsoi/msg/all.hpp"
#include "rsoi/ros2/msg_texts.hpp"

namespace rsoi::ros2 {
namespace {

using W = CdrWriter;
using R = CdrReader;

// ---- shared pieces ---------------------------------------------------------------------------

void PutHeader(W& w, const msg::Header& h, std::int64_t offset_ns) {
  const RosTime t = ToRosTime(h.stamp_ns + offset_ns);
  w.Put<std::int32_t>(t.sec);
  w.Put<std::uint32_t>(t.nanosec);
  w.PutString(h.frame_id);
}
void GetHeader(R& r, msg::Header& h, std::int64_t offset_ns) {
  RosTime t;
  t.sec = r.Get<std::int32_t>();
  t.nanosec = r.Get<std::uint32_t>();
  if (t.nanosec >= 1000000000u) {
    throw CdrError("CDR: header stamp nanosec " + std::to_string(t.nanosec) + " is not below 1e9");
  }
  h.stamp_ns = FromRosTime(t) - offset_ns;
  r.GetString(h.frame_id);
}
template <class V>
void PutXyz(W& w, const V& v) {
  w.Put<double>(v.x());
  w.Put<double>(v.y());
  w.Put<double>(v.z());
}
void GetXyz(R& r, Eigen::Vector3d& v) {
  v.x() = r.Get<double>();
  v.y() = r.Get<double>();
  v.z() = r.Get<double>();
}
void PutQuat(W& w, const Eigen::Quaterniond& q) {
  w.Put<double>(q.x());
  w.Put<double>(q.y());
  w.Put<double>(q.z());
  w.Put<double>(q.w());
}
void GetQuat(R& r, Eigen::Quaterniond& q) {
  q.x() = r.Get<double>();
  q.y() = r.Get<double>();
  q.z() = r.Get<double>();
  q.w() = r.Get<double>();
}
void PutStrings(W& w, const std::vector<std::string>& v) {
  w.PutCount(v.size());
  for (const auto& s : v) w.PutString(s);
}
void GetStrings(R& r, std::vector<std::string>& v) {
  v.resize(r.GetCount(4));  // each string has at least its length
  for (auto& s : v) r.GetString(s);
}
template <class E>
E EnumFromName(std::string_view name) {
  constexpr auto names = RsoiDescribeEnum(E{});
  for (std::size_t i = 0; i < names.names.size(); ++i) {
    if (names.names[i] == name) return static_cast<E>(i);
  }
  return static_cast<E>(names.unknown_as);
}

// ---- per type --------------------------------------------------------------------------------

template <class T>
struct Codec;

template <>
struct Codec<msg::Vector3> {
  static constexpr std::array<Part, 1> kParts{{{"", "geometry_msgs/msg/Vector3Stamped"}}};
  static void Encode(const msg::Vector3& v, std::size_t, std::int64_t off, W& w) {
    PutHeader(w, v.header, off);
    PutXyz(w, v.value);
  }
  static void Decode(R& r, std::size_t, std::int64_t off, msg::Vector3& v) {
    GetHeader(r, v.header, off);
    GetXyz(r, v.value);
  }
};

template <>
struct Codec<msg::Pose> {
  static constexpr std::array<Part, 1> kParts{{{"", "geometry_msgs/msg/PoseStamped"}}};
  static void Encode(const msg::Pose& v, std::size_t, std::int64_t off, W& w) {
    PutHeader(w, v.header, off);
    PutXyz(w, v.position);
    PutQuat(w, v.orientation);
  }
  static void Decode(R& r, std::size_t, std::int64_t off, msg::Pose& v) {
    GetHeader(r, v.header, off);
    GetXyz(r, v.position);
    GetQuat(r, v.orientation);
  }
};

template <>
struct Codec<msg::Twist> {
  static constexpr std::array<Part, 1> kParts{{{"", "geometry_msgs/msg/TwistStamped"}}};
  static void Encode(const msg::Twist& v, std::size_t, std::int64_t off, W& w) {
    PutHeader(w, v.header, off);
    PutXyz(w, v.linear);
    PutXyz(w, v.angular);
  }
  static void Decode(R& r, std::size_t, std::int64_t off, msg::Twist& v) {
    GetHeader(r, v.header, off);
    GetXyz(r, v.linear);
    GetXyz(r, v.angular);
  }
};

template <>
struct Codec<msg::Wrench> {
  static constexpr std::array<Part, 1> kParts{{{"", "geometry_msgs/msg/WrenchStamped"}}};
  static void Encode(const msg::Wrench& v, std::size_t, std::int64_t off, W& w) {
    PutHeader(w, v.header, off);
    PutXyz(w, v.force);
    PutXyz(w, v.torque);
  }
  static void Decode(R& r, std::size_t, std::int64_t off, msg::Wrench& v) {
    GetHeader(r, v.header, off);
    GetXyz(r, v.force);
    GetXyz(r, v.torque);
  }
};

template <>
struct Codec<msg::Transform> {
  static constexpr std::array<Part, 1> kParts{{{"", "geometry_msgs/msg/TransformStamped"}}};
  static void Encode(const msg::Transform& v, std::size_t, std::int64_t off, W& w) {
    PutHeader(w, v.header, off);
    w.PutString(v.child_frame_id);
    PutXyz(w, v.translation);
    PutQuat(w, v.rotation);
  }
  static void Decode(R& r, std::size_t, std::int64_t off, msg::Transform& v) {
    GetHeader(r, v.header, off);
    r.GetString(v.child_frame_id);
    GetXyz(r, v.translation);
    GetQuat(r, v.rotation);
  }
};

template <>
struct Codec<msg::JointState> {
  static constexpr std::array<Part, 1> kParts{{{"", "sensor_msgs/msg/JointState"}}};
  static void Encode(const msg::JointState& v, std::size_t, std::int64_t off, W& w) {
    PutHeader(w, v.header, off);
    PutStrings(w, v.name);
    w.PutSequence(v.position.data(), v.position.size());
    w.PutSequence(v.velocity.data(), v.velocity.size());
    w.PutSequence(v.effort.data(), v.effort.size());
  }
  static void Decode(R& r, std::size_t, std::int64_t off, msg::JointState& v) {
    GetHeader(r, v.header, off);
    GetStrings(r, v.name);
    r.GetSequence(v.position);
    r.GetSequence(v.velocity);
    r.GetSequence(v.effort);
  }
};

template <>
struct Codec<msg::OperatingState> {
  static constexpr std::array<Part, 1> kParts{{{"", "crtk_msgs/msg/OperatingState"}}};
  static void Encode(const msg::OperatingState& v, std::size_t, std::int64_t off, W& w) {
    PutHeader(w, v.header, off);
    w.PutString(msg::ToString(v.state));
    w.PutBool(v.is_homed);
    w.PutBool(v.is_busy);
  }
  static void Decode(R& r, std::size_t, std::int64_t off, msg::OperatingState& v) {
    GetHeader(r, v.header, off);
    // An unknown state (UNDEFINED, or a newer peer's) reads as FAULT, the state that commands nothing.
    v.state = EnumFromName<msg::OperatingState::State>(r.GetString());
    v.is_homed = r.GetBool();
    v.is_busy = r.GetBool();
  }
};

template <>
struct Codec<msg::StateCommand> {
  static constexpr std::array<Part, 1> kParts{{{"", "crtk_msgs/msg/StringStamped"}}};
  static void Encode(const msg::StateCommand& v, std::size_t, std::int64_t off, W& w) {
    PutHeader(w, v.header, off);
    w.PutString(msg::ToString(v.command));
  }
  static void Decode(R& r, std::size_t, std::int64_t off, msg::StateCommand& v) {
    GetHeader(r, v.header, off);
    // An unknown command ("home", "unhome", ...) reads as disable, the one that stops motion.
    v.command = EnumFromName<msg::StateCommand::Command>(r.GetString());
  }
};

template <>
struct Codec<msg::Float64Array> {
  static constexpr std::array<Part, 1> kParts{{{"", "std_msgs/msg/Float64MultiArray"}}};
  static void Encode(const msg::Float64Array& v, std::size_t, std::int64_t, W& w) {
    // layout.dim: one per dimension, stride = the product of this and the later sizes (the
    // convention std_msgs/MultiArrayLayout documents for row-major data).
    w.PutCount(v.shape.size());
    std::uint64_t stride = 1;
    std::vector<std::uint32_t> strides(v.shape.size());
    for (std::size_t i = v.shape.size(); i-- > 0;) {
      stride *= v.shape[i];
      strides[i] = static_cast<std::uint32_t>(stride);
    }
    for (std::size_t i = 0; i < v.shape.size(); ++i) {
      w.PutString(i == 0 ? "rows" : i == 1 ? "cols" : "dim" + std::to_string(i));
      w.Put<std::uint32_t>(v.shape[i]);
      w.Put<std::uint32_t>(strides[i]);
    }
    w.Put<std::uint32_t>(0);  // data_offset
    w.PutSequence(v.data.data(), v.data.size());
  }
  static void Decode(R& r, std::size_t, std::int64_t, msg::Float64Array& v) {
    v.header = {};
    const std::size_t dims = r.GetCount(12);
    v.shape.resize(dims);
    for (std::size_t i = 0; i < dims; ++i) {
      r.GetString();
      v.shape[i] = r.Get<std::uint32_t>();
      r.Get<std::uint32_t>();
    }
    const std::uint32_t data_offset = r.Get<std::uint32_t>();
    std::vector<double> data;
    r.GetSequence(data);
    if (data_offset > data.size()) {
      throw CdrError("CDR: Float64MultiArray data_offset " + std::to_string(data_offset) + " exceeds its " +
                     std::to_string(data.size()) + " values");
    }
    v.data.assign(data.begin() + data_offset, data.end());
  }
};

template <>
struct Codec<msg::ContactEvent> {
  static constexpr std::array<Part, 1> kParts{{{"", "rsoi_msgs/msg/ContactEvent"}}};
  static void Encode(const msg::ContactEvent& v, std::size_t, std::int64_t off, W& w) {
    PutHeader(w, v.header, off);
    w.PutBool(v.in_contact);
    PutXyz(w, v.location);
    w.Put<double>(v.normal_force);
  }
  static void Decode(R& r, std::size_t, std::int64_t off, msg::ContactEvent& v) {
    GetHeader(r, v.header, off);
    v.in_contact = r.GetBool();
    GetXyz(r, v.location);
    v.normal_force = r.Get<double>();
  }
};

template <>
struct Codec<msg::TissueEstimate> {
  static constexpr std::array<Part, 1> kParts{{{"", "rsoi_msgs/msg/TissueEstimate"}}};
  static void Encode(const msg::TissueEstimate& v, std::size_t, std::int64_t off, W& w) {
    PutHeader(w, v.header, off);
    w.PutString(v.model);
    PutStrings(w, v.parameter_names);
    w.PutSequence(v.parameters.data(), v.parameters.size());
    w.Put<double>(v.stiffness);
    w.Put<double>(v.stiffness_index);
    w.PutBool(v.converged);
    w.Put<double>(v.residual);
    w.PutBool(v.in_contact);
    PutXyz(w, v.contact_location);
  }
  static void Decode(R& r, std::size_t, std::int64_t off, msg::TissueEstimate& v) {
    GetHeader(r, v.header, off);
    r.GetString(v.model);
    GetStrings(r, v.parameter_names);
    r.GetSequence(v.parameters);
    v.stiffness = r.Get<double>();
    v.stiffness_index = r.Get<double>();
    v.converged = r.GetBool();
    v.residual = r.Get<double>();
    v.in_contact = r.GetBool();
    GetXyz(r, v.contact_location);
  }
};

template <>
struct Codec<msg::ModeCommand> {
  static constexpr std::array<Part, 1> kParts{{{"", "rsoi_msgs/msg/ModeCommand"}}};
  static void Encode(const msg::ModeCommand& v, std::size_t, std::int64_t off, W& w) {
    PutHeader(w, v.header, off);
    w.PutString(v.mode);
    w.Put<std::uint64_t>(v.request_id);
  }
  static void Decode(R& r, std::size_t, std::int64_t off, msg::ModeCommand& v) {
    GetHeader(r, v.header, off);
    r.GetString(v.mode);
    v.request_id = r.Get<std::uint64_t>();
  }
};

template <>
struct Codec<msg::ModeAck> {
  static constexpr std::array<Part, 1> kParts{{{"", "rsoi_msgs/msg/ModeAck"}}};
  static void Encode(const msg::ModeAck& v, std::size_t, std::int64_t off, W& w) {
    PutHeader(w, v.header, off);
    w.Put<std::uint64_t>(v.request_id);
    w.PutString(v.mode);
    w.PutString(v.previous_mode);
    w.PutBool(v.success);
    w.PutString(v.message);
    PutStrings(w, v.activated);
    PutStrings(w, v.deactivated);
  }
  static void Decode(R& r, std::size_t, std::int64_t off, msg::ModeAck& v) {
    GetHeader(r, v.header, off);
    v.request_id = r.Get<std::uint64_t>();
    r.GetString(v.mode);
    r.GetString(v.previous_mode);
    v.success = r.GetBool();
    r.GetString(v.message);
    GetStrings(r, v.activated);
    GetStrings(r, v.deactivated);
  }
};

template <>
struct Codec<msg::Polygon2D> {
  static constexpr std::array<Part, 1> kParts{{{"", "geometry_msgs/msg/PolygonStamped"}}};
  static void Encode(const msg::Polygon2D& v, std::size_t, std::int64_t off, W& w) {
    PutHeader(w, v.header, off);
    w.PutCount(v.points.size());
    for (const auto& p : v.points) {
      w.Put<float>(static_cast<float>(p.x()));
      w.Put<float>(static_cast<float>(p.y()));
      w.Put<float>(0.0f);
    }
  }
  static void Decode(R& r, std::size_t, std::int64_t off, msg::Polygon2D& v) {
    GetHeader(r, v.header, off);
    v.points.resize(r.GetCount(12));
    for (auto& p : v.points) {
      p.x() = r.Get<float>();
      p.y() = r.Get<float>();
      r.Get<float>();
    }
  }
};

// sensor_msgs/Image. The pixels are shared, immutable: encoding copies them once into the
// message; decoding makes one buffer the decoded Image shares.
void PutImage(W& w, const msg::Image& v, const msg::Header& header, std::int64_t off) {
  PutHeader(w, header, off);
  w.Put<std::uint32_t>(v.height);
  w.Put<std::uint32_t>(v.width);
  w.PutString(v.encoding);
  w.Put<std::uint8_t>(0);  // is_bigendian: RSOI's multi-byte pixels are the host's, little-endian
  w.Put<std::uint32_t>(v.stride);
  const std::size_t n = v.data ? v.data->size() : 0;
  std::uint8_t* dst = w.PutOctets(n);
  if (n > 0) std::memcpy(dst, v.data->data(), n);
}
void GetImage(R& r, msg::Image& v, std::int64_t off) {
  GetHeader(r, v.header, off);
  v.height = r.Get<std::uint32_t>();
  v.width = r.Get<std::uint32_t>();
  r.GetString(v.encoding);
  const bool big_endian = r.Get<std::uint8_t>() != 0;
  v.stride = r.Get<std::uint32_t>();
  std::size_t n = 0;
  const std::uint8_t* p = r.GetOctets(n);
  if (static_cast<std::uint64_t>(v.stride) * v.height > n) {
    throw CdrError("CDR: sensor_msgs/Image of " + std::to_string(v.height) + " rows of " + std::to_string(v.stride) +
                   " bytes has only " + std::to_string(n) + " bytes of data");
  }
  if (big_endian && v.encoding != "rgb8" && v.encoding != "bgr8" && v.encoding != "mono8" && v.encoding != "rgba8") {
    throw CdrError("CDR: big-endian " + v.encoding + " pixels are not supported (RSOI images are little-endian)");
  }
  v.data = std::make_shared<const std::vector<std::uint8_t>>(p, p + n);
}

template <>
struct Codec<msg::Image> {
  static constexpr std::array<Part, 1> kParts{{{"", "sensor_msgs/msg/Image"}}};
  static void Encode(const msg::Image& v, std::size_t, std::int64_t off, W& w) { PutImage(w, v, v.header, off); }
  static void Decode(R& r, std::size_t, std::int64_t off, msg::Image& v) { GetImage(r, v, off); }
};

template <>
struct Codec<msg::StereoImage> {
  static constexpr std::array<Part, 2> kParts{
      {{"/left", "sensor_msgs/msg/Image"}, {"/right", "sensor_msgs/msg/Image"}}};
  // Each eye carries the pair's header (its stamp is the pair's; the eye's own frame id when set).
  static msg::Header EyeHeader(const msg::StereoImage& v, const msg::Image& eye) {
    msg::Header h = v.header;
    if (!eye.header.frame_id.empty()) h.frame_id = eye.header.frame_id;
    return h;
  }
  static void Encode(const msg::StereoImage& v, std::size_t part, std::int64_t off, W& w) {
    const msg::Image& eye = part == 0 ? v.left : v.right;
    PutImage(w, eye, EyeHeader(v, eye), off);
  }
  static void Decode(R& r, std::size_t part, std::int64_t off, msg::StereoImage& v) {
    msg::Image& eye = part == 0 ? v.left : v.right;
    GetImage(r, eye, off);
    v.header.stamp_ns = eye.header.stamp_ns;
    if (part == 0) v.header.frame_id = eye.header.frame_id;
  }
};

/// The right camera's P[3] = -fx * baseline, nudged by an ulp or two when needed so that
/// -P[3] / fx gives the baseline back exactly (a replay sees the very value that was recorded).
double RightTx(double fx, double baseline) {
  const double tx = -fx * baseline;
  double up = tx, down = tx;
  for (int i = 0; i < 4; ++i) {
    if (-up / fx == baseline) return up;
    if (-down / fx == baseline) return down;
    up = std::nextafter(up, std::numeric_limits<double>::infinity());
    down = std::nextafter(down, -std::numeric_limits<double>::infinity());
  }
  return tx;
}

// A stereo CameraInfo is what ROS stereo drivers publish: the left camera's on the topic, the
// right one's on <topic>/right, whose projection holds the baseline (P[3] = -fx * baseline).
template <>
struct Codec<msg::CameraInfo> {
  static constexpr std::array<Part, 2> kParts{
      {{"", "sensor_msgs/msg/CameraInfo"}, {"/right", "sensor_msgs/msg/CameraInfo"}}};
  static void Encode(const msg::CameraInfo& v, std::size_t part, std::int64_t off, W& w) {
    PutHeader(w, v.header, off);
    w.Put<std::uint32_t>(v.height);
    w.Put<std::uint32_t>(v.width);
    w.PutString(v.distortion_model);
    w.PutSequence(v.d.data(), v.d.size());
    w.PutArray(v.k.data(), 9);
    w.PutArray(v.r.data(), 9);
    std::array<double, 12> p = v.p;
    if (part == 1) p[3] = p[0] != 0.0 ? RightTx(p[0], v.baseline_m) : 0.0;
    w.PutArray(p.data(), 12);
    w.Put<std::uint32_t>(0);                              // binning_x
    w.Put<std::uint32_t>(0);                              // binning_y
    for (int i = 0; i < 4; ++i) w.Put<std::uint32_t>(0);  // roi: the full image
    w.PutBool(false);
  }
  static void Decode(R& r, std::size_t part, std::int64_t off, msg::CameraInfo& v) {
    if (part == 1) {  // the right camera: only its baseline is new
      msg::CameraInfo right;
      Decode(r, 0, off, right);
      v.baseline_m = right.p[0] != 0.0 ? -right.p[3] / right.p[0] : 0.0;
      return;
    }
    GetHeader(r, v.header, off);
    v.height = r.Get<std::uint32_t>();
    v.width = r.Get<std::uint32_t>();
    r.GetString(v.distortion_model);
    r.GetSequence(v.d);
    r.GetArray(v.k.data(), 9);
    r.GetArray(v.r.data(), 9);
    r.GetArray(v.p.data(), 12);
    for (int i = 0; i < 6; ++i) r.Get<std::uint32_t>();
    r.GetBool();
  }
};

// sensor_msgs/PointCloud2, one row (height 1), fields in this order when present: x y z
// (FLOAT32), normal_x normal_y normal_z (FLOAT32), rgb (FLOAT32 holding 0x00RRGGBB, as PCL and
// rviz pack it), row col (INT32, the source pixel).
constexpr std::uint8_t kInt32 = 5, kUint32 = 6, kFloat32 = 7;

struct Field {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
  std::uint32_t count = 1;
};

template <>
struct Codec<msg::PointCloud> {
  static constexpr std::array<Part, 1> kParts{{{"", "sensor_msgs/msg/PointCloud2"}}};
  static void Encode(const msg::PointCloud& v, std::size_t, std::int64_t off, W& w) {
    static const msg::PointCloudData kEmpty;
    const msg::PointCloudData& d = v.data ? *v.data : kEmpty;
    const std::size_t n = d.size();
    const bool normals = d.normals.size() == n && n > 0;
    const bool rgb = d.rgb.size() == n && n > 0;
    const bool pixels = d.row.size() == n && d.col.size() == n && n > 0;
    std::array<Field, 9> fields;
    std::size_t count = 0;
    std::uint32_t step = 0;
    auto add = [&](const char* name, std::uint8_t type) {
      fields[count++] = Field{name, step, type, 1};
      step += 4;
    };
    add("x", kFloat32), add("y", kFloat32), add("z", kFloat32);
    if (normals) add("normal_x", kFloat32), add("normal_y", kFloat32), add("normal_z", kFloat32);
    if (rgb) add("rgb", kFloat32);
    if (pixels) add("row", kInt32), add("col", kInt32);
    PutHeader(w, v.header, off);
    w.Put<std::uint32_t>(1);                              // height
    w.Put<std::uint32_t>(static_cast<std::uint32_t>(n));  // width
    w.PutCount(count);
    for (std::size_t i = 0; i < count; ++i) {
      w.PutString(fields[i].name);
      w.Put<std::uint32_t>(fields[i].offset);
      w.Put<std::uint8_t>(fields[i].datatype);
      w.Put<std::uint32_t>(fields[i].count);
    }
    w.PutBool(false);
    w.Put<std::uint32_t>(step);
    w.Put<std::uint32_t>(static_cast<std::uint32_t>(step * n));
    std::uint8_t* out = w.PutOctets(step * n);
    bool dense = true;
    for (std::size_t i = 0; i < n; ++i) {
      std::uint8_t* p = out + i * step;
      std::memcpy(p, d.xyz[i].data(), 12);
      dense = dense && d.xyz[i].allFinite();
      std::size_t at = 12;
      if (normals) {
        std::memcpy(p + at, d.normals[i].data(), 12);
        at += 12;
      }
      if (rgb) {
        const std::uint32_t packed =
            (std::uint32_t{d.rgb[i][0]} << 16) | (std::uint32_t{d.rgb[i][1]} << 8) | d.rgb[i][2];
        std::memcpy(p + at, &packed, 4);
        at += 4;
      }
      if (pixels) {
        std::memcpy(p + at, &d.row[i], 4);
        std::memcpy(p + at + 4, &d.col[i], 4);
      }
    }
    w.PutBool(dense);
  }
  static void Decode(R& r, std::size_t, std::int64_t off, msg::PointCloud& v) {
    GetHeader(r, v.header, off);
    const std::uint32_t height = r.Get<std::uint32_t>();
    const std::uint32_t width = r.Get<std::uint32_t>();
    std::vector<Field> fields(r.GetCount(13));
    for (auto& f : fields) {
      r.GetString(f.name);
      f.offset = r.Get<std::uint32_t>();
      f.datatype = r.Get<std::uint8_t>();
      f.count = r.Get<std::uint32_t>();
    }
    if (r.GetBool()) throw CdrError("CDR: big-endian PointCloud2 data is not supported");
    const std::uint32_t step = r.Get<std::uint32_t>();
    const std::uint32_t row_step = r.Get<std::uint32_t>();
    std::size_t size = 0;
    const std::uint8_t* data = r.GetOctets(size);
    r.GetBool();  // is_dense
    const std::uint64_t n = std::uint64_t{height} * width;
    if (std::uint64_t{row_step} * height > size || std::uint64_t{step} * width > row_step) {
      throw CdrError("CDR: PointCloud2 of " + std::to_string(height) + " x " + std::to_string(width) + " points of " +
                     std::to_string(step) + " bytes (rows of " + std::to_string(row_step) + ") has only " +
                     std::to_string(size) + " bytes of data");
    }
    auto find = [&](std::string_view name, std::uint8_t type1, std::uint8_t type2) -> const Field* {
      for (const auto& f : fields) {
        if (f.name == name) {
          if ((f.datatype != type1 && f.datatype != type2) || f.offset + 4 > step) {
            throw CdrError("CDR: PointCloud2 field " + f.name + " has datatype " + std::to_string(f.datatype) +
                           " at offset " + std::to_string(f.offset) + " (expected a 4-byte field inside the " +
                           std::to_string(step) + "-byte point)");
          }
          return &f;
        }
      }
      return nullptr;
    };
    const Field* xyz[3] = {find("x", kFloat32, kFloat32), find("y", kFloat32, kFloat32), find("z", kFloat32, kFloat32)};
    if (!xyz[0] || !xyz[1] || !xyz[2]) throw CdrError("CDR: PointCloud2 without FLOAT32 x, y and z fields");
    const Field* nrm[3] = {find("normal_x", kFloat32, kFloat32), find("normal_y", kFloat32, kFloat32),
                           find("normal_z", kFloat32, kFloat32)};
    const Field* rgb = find("rgb", kFloat32, kUint32);
    if (rgb == nullptr) rgb = find("rgba", kFloat32, kUint32);
    const Field* row = find("row", kInt32, kInt32);
    const Field* col = find("col", kInt32, kInt32);
    auto out = std::make_shared<msg::PointCloudData>();
    out->xyz.resize(n);
    if (nrm[0] && nrm[1] && nrm[2]) out->normals.resize(n);
    if (rgb) out->rgb.resize(n);
    if (row && col) out->row.resize(n), out->col.resize(n);
    auto f32 = [](const std::uint8_t* p) {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    };
    for (std::uint64_t i = 0; i < n; ++i) {
      const std::uint8_t* p = data + (i / width) * row_step + (i % width) * step;
      for (int k = 0; k < 3; ++k) out->xyz[i][k] = f32(p + xyz[k]->offset);
      if (!out->normals.empty()) {
        for (int k = 0; k < 3; ++k) out->normals[i][k] = f32(p + nrm[k]->offset);
      }
      if (rgb) {
        std::uint32_t packed;
        std::memcpy(&packed, p + rgb->offset, 4);
        out->rgb[i] = {static_cast<std::uint8_t>(packed >> 16), static_cast<std::uint8_t>(packed >> 8),
                       static_cast<std::uint8_t>(packed)};
      }
      if (!out->row.empty()) {
        std::memcpy(&out->row[i], p + row->offset, 4);
        std::memcpy(&out->col[i], p + col->offset, 4);
      }
    }
    v.data = std::move(out);
  }
};

template <class T>
constexpr Mapping MakeMapping() {
  return Mapping{
      T::kTypeName,
      T::kTypeVersion,
      std::span<const Part>(Codec<T>::kParts),
      [](const void* value, std::size_t part, std::int64_t off, W& w) {
        w.Start();
        Codec<T>::Encode(*static_cast<const T*>(value), part, off, w);
      },
      [](R& r, std::size_t part, std::int64_t off, void* value) {
        Codec<T>::Decode(r, part, off, *static_cast<T*>(value));
      },
      [](void* value) -> msg::Header& { return static_cast<T*>(value)->header; },
  };
}

const std::array<Mapping, 18> kMappings{
    MakeMapping<msg::Vector3>(),        MakeMapping<msg::Pose>(),           MakeMapping<msg::Twist>(),
    MakeMapping<msg::Wrench>(),         MakeMapping<msg::Transform>(),      MakeMapping<msg::JointState>(),
    MakeMapping<msg::OperatingState>(), MakeMapping<msg::StateCommand>(),   MakeMapping<msg::Float64Array>(),
    MakeMapping<msg::ContactEvent>(),   MakeMapping<msg::TissueEstimate>(), MakeMapping<msg::ModeCommand>(),
    MakeMapping<msg::ModeAck>(),        MakeMapping<msg::Polygon2D>(),      MakeMapping<msg::Image>(),
    MakeMapping<msg::StereoImage>(),    MakeMapping<msg::CameraInfo>(),     MakeMapping<msg::PointCloud>(),
};

/// "pkg/Name" or "pkg/msg/Name" -> "pkg/msg/Name"; an unqualified name resolves in `package`.
std::string Qualify(std::string_view type, std::string_view package) {
  const auto slash = type.find('/');
  if (slash == std::string_view::npos) return std::string(package) + "/msg/" + std::string(type);
  if (type.find('/', slash + 1) != std::string_view::npos) return std::string(type);
  return std::string(type.substr(0, slash)) + "/msg/" + std::string(type.substr(slash + 1));
}

bool IsPrimitive(std::string_view t) {
  static const std::set<std::string_view> kPrimitives{"bool",   "byte",  "char",   "float32", "float64",
                                                      "int8",   "uint8", "int16",  "uint16",  "int32",
                                                      "uint32", "int64", "uint64", "string",  "wstring"};
  return kPrimitives.contains(t) || t.starts_with("string<") || t.starts_with("wstring<");
}

/// The message types a .msg text's fields use, each as written ("std_msgs/Header").
std::vector<std::string> FieldTypes(std::string_view text) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    const auto b = line.find_first_not_of(" \t");
    if (b == std::string_view::npos) continue;
    line = line.substr(b);
    std::string_view type = line.substr(0, line.find_first_of(" \t"));
    if (const auto bracket = type.find('['); bracket != std::string_view::npos) type = type.substr(0, bracket);
    if (line.find('=') != std::string_view::npos && IsPrimitive(type)) continue;  // a constant
    if (!IsPrimitive(type)) out.emplace_back(type);
  }
  return out;
}

void AppendDependencies(std::string_view type, std::string& out, std::set<std::string>& seen) {
  const std::string_view text = MsgText(type);
  const std::string_view package = type.substr(0, type.find('/'));
  for (const std::string& written : FieldTypes(text)) {
    const std::string full = Qualify(written, package);
    if (!seen.insert(full).second) continue;
    const std::string_view dep = MsgText(full);
    if (dep.empty()) throw std::invalid_argument(std::string(type) + " uses " + written + ", which is not shipped");
    out += '\n';
    out.append(80, '=');
    out += "\nMSG: " + written + "\n";
    out += dep;
    AppendDependencies(full, out, seen);
  }
}

}  // namespace

RosTime ToRosTime(std::int64_t ns) {
  std::int64_t sec = ns / 1000000000;
  std::int64_t rem = ns % 1000000000;
  if (rem < 0) {
    rem += 1000000000;
    --sec;
  }
  return {static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(rem)};
}

std::int64_t FromRosTime(RosTime t) { return std::int64_t{t.sec} * 1000000000 + t.nanosec; }

std::span<const Mapping> Mappings() { return kMappings; }

const Mapping* FindMapping(std::string_view rsoi_type, int version) {
  for (const auto& m : kMappings) {
    if (m.rsoi_type == rsoi_type && m.rsoi_version == version) return &m;
  }
  return nullptr;
}

const Mapping* FindMappingByRosType(std::string_view ros_type, std::size_t* part) {
  for (const auto& m : kMappings) {
    for (std::size_t i = 0; i < m.parts.size(); ++i) {
      if (m.parts[i].type == ros_type) {
        if (part) *part = i;
        return &m;
      }
    }
  }
  return nullptr;
}

std::string_view MsgText(std::string_view ros_type) {
  for (const auto& t : detail::kMsgTexts) {
    if (t.name == ros_type) return t.text;
  }
  return {};
}

std::vector<std::string> MsgTypes() {
  std::vector<std::string> out;
  for (const auto& t : detail::kMsgTexts) out.emplace_back(t.name);
  std::sort(out.begin(), out.end());
  return out;
}

std::string MsgSchema(std::string_view ros_type) {
  const std::string_view text = MsgText(ros_type);
  if (text.empty()) throw std::invalid_argument("no .msg text is shipped for " + std::string(ros_type));
  std::string out(text);
  std::set<std::string> seen{std::string(ros_type)};
  AppendDependencies(ros_type, out, seen);
  return out;
}

std::string DdsTypeName(std::string_view ros_type) {
  std::string out;
  std::size_t pos = 0;
  while (true) {
    const auto slash = ros_type.find('/', pos);
    if (slash == std::string_view::npos) break;
    out += std::string(ros_type.substr(pos, slash - pos)) + "::";
    pos = slash + 1;
  }
  return out + "dds_::" + std::string(ros_type.substr(pos)) + "_";
}

}  // namespace rsoi::ros2
