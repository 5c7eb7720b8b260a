#pragma once
/// @file
/// What `rsoi topic list | echo | hz` need from DDS: the topics on a domain, from the DCPS
/// builtin topics (as `ros2 topic list` finds them), and a subscription that hands over each
/// sample's CDR bytes whatever its type. Names are demangled as rmw_cyclonedds does: DDS topic
/// "rt/PSM1/measured_cp" is ROS topic "/PSM1/measured_cp", type
/// "geometry_msgs::msg::dds_::PoseStamped_" is "geometry_msgs/msg/PoseStamped". This header names
/// no DDS type.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "transport/dds/security.hpp"

namespace rsoi::framework {

struct DiscoveredTopic {
  std::string dds_topic;                ///< "rt/PSM1/measured_cp", "slave/measured_cp"
  std::string name;                     ///< ROS name for ROS 2 topics ("/PSM1/measured_cp"), else the DDS topic
  std::string dds_type;                 ///< "geometry_msgs::msg::dds_::PoseStamped_", "rsoi::dds::Pose"
  std::string type;                     ///< "geometry_msgs/msg/PoseStamped", "rsoi.msg.Pose/1"
  bool ros2 = false;                    ///< a ROS 2 topic ("rt/" prefix, dds_ type)
  std::vector<std::string> partitions;  ///< of its writers (empty: the default partition)
  bool latched = false;                 ///< every writer is TRANSIENT_LOCAL (a reader then asks for that too)
  int publishers = 0;
  int subscribers = 0;
};

/// "rt/a/b" -> "/a/b" ("" when not a ROS 2 topic name).
std::string DemangleRos2Topic(const std::string& dds_topic);
/// "pkg::msg::dds_::Name_" -> "pkg/msg/Name"; "rsoi::dds::Pose" -> "rsoi.msg.Pose/1"; else as given.
std::string DemangleType(const std::string& dds_type);

/// Every topic with a writer or reader on the domain, heard for `wait_s` seconds (discovery takes
/// a moment), sorted by name; the builtin and RSOI runtime topics are left out. `security`: the
/// participant joins with this identity (DDS Security), and then sees the endpoints of the
/// deployment's authenticated participants (and, unsecured, none of theirs).
std::vector<DiscoveredTopic> DiscoverTopics(int domain_id, double wait_s,
                                            const ParticipantSecurity* security = nullptr);

/// A reader of any topic that keeps each sample's bytes (encapsulation header included): XCDR1
/// and XCDR2, reliable, in the topic's partitions, keep-last `depth`; secured with `security` when
/// set (its permissions must grant the subscription).
class RawTopicReader {
 public:
  virtual ~RawTopicReader() = default;
  /// Waits up to `timeout_s` for the next sample; false on timeout.
  virtual bool Next(std::vector<std::uint8_t>& bytes, double timeout_s) = 0;
  /// Publishers matched now.
  virtual int matched() const = 0;
};
std::unique_ptr<RawTopicReader> CreateRawTopicReader(int domain_id, const DiscoveredTopic& topic,
                                                     std::size_t depth = 100,
                                                     const ParticipantSecurity* security = nullptr);

}  // namespace rsoi::framework
