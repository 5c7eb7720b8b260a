#pragma once
/// @file
/// What every Cyclone DDS endpoint of the framework shares (RSOI's own topics in
/// framework/transport/dds, ROS 2's in framework/transport/ros2, `rsoi topic`): an owned
/// dds_qos_t, a manifest QoS end applied to it, Cyclone's reason for a return code. Private to the
/// transports: this header includes Cyclone DDS.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include <dds/dds.h>

#include "manifest/manifest.hpp"

namespace rsoi::framework::dds {

inline std::string Reason(dds_return_t rc) { return dds_strretcode(rc < 0 ? -rc : rc); }

inline dds_duration_t Duration(double seconds) { return static_cast<dds_duration_t>(std::llround(seconds * 1e9)); }

/// An owned dds_qos_t.
struct Qos {
  dds_qos_t* q = dds_create_qos();
  Qos() = default;
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  ~Qos() { dds_delete_qos(q); }
};

/// One end's reliability (100 ms max blocking), keep-last history, durability, deadline, lease.
inline void Apply(const QosEnd& e, std::size_t history, Qos& qos) {
  dds_qset_reliability(qos.q,
                       e.reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_history(qos.q, DDS_HISTORY_KEEP_LAST, static_cast<std::int32_t>(history));
  dds_qset_durability(
      qos.q, e.durability == Durability::kTransientLocal ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  if (e.deadline_s > 0) dds_qset_deadline(qos.q, Duration(e.deadline_s));
  if (e.liveliness_lease_s > 0) dds_qset_liveliness(qos.q, DDS_LIVELINESS_AUTOMATIC, Duration(e.liveliness_lease_s));
}

}  // namespace rsoi::framework::dds
