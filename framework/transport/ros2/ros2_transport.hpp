#pragma once
/// @file
/// ROS 2 endpoints (DESIGN §6, §11): ports published to and subscribed from ROS 2 topics over
/// Cyclone DDS, as rmw_cyclonedds names and encodes them — DDS topic `rt` + the ROS name, type
/// `pkg::msg::dds_::Name_`, keyless, XCDR1, the default partition — with the CDR of the one ROS 2
/// mapping (libraries/ros2). This header names no DDS type.

#include <cstdint>
#include <memory>
#include <string>

#include "transport/dds/security.hpp"
#include "transport/transport.hpp"

namespace rsoi::framework {

/// A transport whose topics are ROS 2 names ("/PSM1/measured_cp"). A type that maps to several
/// ROS 2 messages (StereoImage: `<topic>/left`, `<topic>/right`) has a DDS endpoint per part.
class Ros2Transport : public RemoteTransport {
 public:
  /// ROS time = runtime time + offset: the epoch of the run's start under the real clock, 0 under
  /// the sim clock (sim time is published as such, with /clock).
  virtual void SetTimeOffset(std::int64_t offset_ns) = 0;
  /// Counters of the /clock publisher (sim clock only).
  virtual std::uint64_t clock_published() const = 0;
};

/// One participant on `domain_id` (ROS_DOMAIN_ID's meaning). `publish_clock`: publish
/// rosgraph_msgs/msg/Clock on /clock as the written samples' times advance (sim clock).
/// `handoff`: how its writers reach Cyclone (a publisher thread, or within the tick). Throws
/// std::runtime_error with Cyclone's reason when the participant cannot be created. `security`: a
/// secured participant (DDS Security; framework/transport/dds/security.hpp), else a plain one.
std::unique_ptr<Ros2Transport> CreateRos2Transport(int domain_id, bool publish_clock,
                                                   Handoff handoff = Handoff::kThread,
                                                   const ParticipantSecurity* security = nullptr);

/// The DDS topic of a ROS 2 topic name: "/PSM1/measured_cp" -> "rt/PSM1/measured_cp".
std::string Ros2DdsTopic(const std::string& ros_name);

}  // namespace rsoi::framework
