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

/// A waitset on read conditions (any sample state) of one or more readers, made on first use:
/// what a reader whose instance wakes on arrival blocks in (Cyclone's receive thread signals it).
class ArrivalWait {
 public:
  ArrivalWait() = default;
  ArrivalWait(const ArrivalWait&) = delete;
  ArrivalWait& operator=(const ArrivalWait&) = delete;
  ~ArrivalWait() { Reset(); }

  /// Blocks until one of `readers` holds a sample or `timeout_ns` passes; false on a timeout (or
  /// when the waitset cannot be made, after sleeping the timeout: the caller then polls).
  bool Wait(const dds_entity_t* readers, std::size_t n, std::int64_t timeout_ns) {
    if (waitset_ == 0) {
      waitset_ = dds_create_waitset(dds_get_participant(readers[0]));
      for (std::size_t i = 0; i < n && waitset_ > 0; ++i) {
        const dds_entity_t rc = dds_create_readcondition(readers[i], DDS_ANY_STATE);
        if (rc < 0 || dds_waitset_attach(waitset_, rc, 0) < 0) {
          Reset();
          waitset_ = -1;
        }
      }
    }
    if (waitset_ < 0) {
      dds_sleepfor(timeout_ns);
      return false;
    }
    return dds_waitset_wait(waitset_, nullptr, 0, timeout_ns) > 0;
  }
  /// Deletes the waitset (before its readers are deleted).
  void Reset() {
    if (waitset_ > 0) dds_delete(waitset_);
    waitset_ = 0;
  }

 private:
  dds_entity_t waitset_ = 0;  // 0: not made yet; < 0: could not be made
};

}  // namespace rsoi::framework::dds
