#pragma once
/// @file
/// The one ROS 2 mapping (DESIGN §11): each standard RSOI message type <-> the ROS 2 message a ROS
/// user would publish for it, its `.msg` text (for MCAP `ros2msg` schemas and the live view) and
/// its CDR encoding. DDS endpoints with ROS 2 names, MCAP channels and Foxglove channels all use
/// this table, so a topic looks the same live, recorded and in ROS 2.
///
/// A type maps to one ROS 2 message, except StereoImage, which maps to two sensor_msgs/Image
/// "parts" (`<topic>/left`, `<topic>/right`), as a ROS stereo driver publishes them and as
/// Foxglove's image panel wants them, and CameraInfo, whose stereo baseline goes as the right
/// camera's CameraInfo on `<topic>/right` (P[3] = -fx * baseline, as ROS keeps it; -P[3] / fx
/// gives about nine baselines in ten back exactly, the others to one ulp).
///
/// What the ROS side cannot hold: the header's sequence number (ROS 2 dropped Header.seq; MCAP
/// keeps it in the Message record's `sequence`), Float64Array's
/// header (std_msgs/Float64MultiArray has none), Polygon2D's doubles (Point32 is float32).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rsoi/msg/header.hpp"
#include "rsoi/ros2/cdr.hpp"

namespace rsoi::ros2 {

/// One ROS 2 message a type maps to.
struct Part {
  std::string_view suffix;  ///< appended to the topic: "" (the topic itself), "/left", "/right"
  std::string_view type;    ///< "geometry_msgs/msg/PoseStamped"
};

/// How one RSOI type travels as ROS 2 messages. Stamps: ROS time = header.stamp_ns + offset_ns
/// (0 for recordings in runtime time; the epoch offset for a live ROS 2 peer under the real clock).
struct Mapping {
  std::string_view rsoi_type;  ///< "rsoi.msg.Pose"
  int rsoi_version;            ///< 1
  std::span<const Part> parts;
  /// Writes part `part` of the value (a T*) as CDR, encapsulation header included (w.Start()).
  void (*encode)(const void* value, std::size_t part, std::int64_t offset_ns, CdrWriter& w);
  /// Reads part `part` into the value (other parts' fields untouched). Throws CdrError.
  void (*decode)(CdrReader& r, std::size_t part, std::int64_t offset_ns, void* value);
  /// The value's header.
  msg::Header& (*header)(void* value);
};

/// Every mapping, in a stable order.
std::span<const Mapping> Mappings();
/// The mapping of an RSOI type, or nullptr when it has none.
const Mapping* FindMapping(std::string_view rsoi_type, int version);
/// The mapping whose part has this ROS 2 type (the first, for sensor_msgs/msg/Image), or nullptr.
const Mapping* FindMappingByRosType(std::string_view ros_type, std::size_t* part = nullptr);

/// The `.msg` text of a shipped ROS 2 message ("" when it is not shipped).
std::string_view MsgText(std::string_view ros_type);
/// Every shipped ROS 2 message type ("pkg/msg/Name"), sorted.
std::vector<std::string> MsgTypes();
/// The MCAP / rosbag2 `ros2msg` schema: the type's text, then each dependency once, depth first,
/// after a line of 80 '=' and "MSG: pkg/Name". Throws std::invalid_argument for an unknown type.
std::string MsgSchema(std::string_view ros_type);
/// rmw_cyclonedds' DDS type name: "geometry_msgs/msg/PoseStamped" -> "geometry_msgs::msg::dds_::PoseStamped_".
std::string DdsTypeName(std::string_view ros_type);

/// ROS time (sec, nanosec) of a runtime time plus offset, and back.
struct RosTime {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
};
RosTime ToRosTime(std::int64_t ns);
std::int64_t FromRosTime(RosTime t);

/// Typed conveniences for tests and tools.
template <class T>
void Encode(const T& value, CdrWriter& w, std::size_t part = 0, std::int64_t offset_ns = 0) {
  const Mapping* m = FindMapping(T::kTypeName, T::kTypeVersion);
  if (m == nullptr) throw std::invalid_argument(std::string(T::kTypeName) + " has no ROS 2 mapping");
  m->encode(&value, part, offset_ns, w);
}
template <class T>
void Decode(const std::vector<std::uint8_t>& bytes, T& value, std::size_t part = 0, std::int64_t offset_ns = 0) {
  const Mapping* m = FindMapping(T::kTypeName, T::kTypeVersion);
  if (m == nullptr) throw std::invalid_argument(std::string(T::kTypeName) + " has no ROS 2 mapping");
  CdrReader r(bytes.data(), bytes.size());
  m->decode(r, part, offset_ns, &value);
}

}  // namespace rsoi::ros2
