#pragma once
/// @file
/// A Cyclone DDS sertype whose samples are serialized CDR bytes, as rmw_cyclonedds' own is: the
/// ROS 2 endpoints encode and decode with the one ROS 2 mapping (libraries/ros2) and hand Cyclone
/// the bytes, so no idlc-generated struct and no second converter exist for the ROS 2 types. The
/// type is keyless (TOPICKIND_NO_KEY) and sends no XTypes type information, so endpoints match
/// ROS 2's on topic and type name alone (interop.md §1). Private to framework/transport/ros2.

#include <atomic>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>

#if defined(__SANITIZE_THREAD__)
extern "C" void __tsan_acquire(void* addr);  // NOLINT(bugprone-reserved-identifier): TSan's API
extern "C" void __tsan_release(void* addr);  // NOLINT(bugprone-reserved-identifier)
#endif

namespace rsoi::framework::ros2dds {

/// For the thread sanitizer: a serdata made on one thread (a publisher thread) and taken on
/// another (a tick) passes through Cyclone's locks and atomics, which Debian's uninstrumented
/// libddsc hides from it. HandOver before dds_writecdr and TakeOver after dds_takecdr say so.
inline void HandOver([[maybe_unused]] const ddsi_serdata* d) {
#if defined(__SANITIZE_THREAD__)
  __tsan_release(const_cast<ddsi_serdata*>(d));
#endif
}
inline void TakeOver([[maybe_unused]] const ddsi_serdata* d) {
#if defined(__SANITIZE_THREAD__)
  __tsan_acquire(const_cast<ddsi_serdata*>(d));
#endif
}

/// One serialized sample: the 4-byte encapsulation header, then the CDR body, in a buffer
/// zero-padded to a multiple of 4 (the protocol may read up to there).
struct RawSerdata : ddsi_serdata {
  std::vector<std::uint8_t> buf;
  std::uint32_t size = 0;  ///< bytes of the sample (buf.size() rounded up to 4)
  void Assign(const std::uint8_t* data, std::size_t n) {
    buf.assign((n + 3) & ~std::size_t{3}, 0);
    if (n > 0) std::memcpy(buf.data(), data, n);
    size = static_cast<std::uint32_t>(n);
    Publish();
  }
  /// Filled: called by the thread that filled the bytes, last. A received serdata is filled by
  /// Cyclone's receive thread and handed to the taking thread through locks inside libddsc, which
  /// the thread sanitizer cannot see; this release and the acquire in Bytes() are the
  /// happens-before it can (free in the generated code: a plain store and load on x86).
  void Publish() { published.store(true, std::memory_order_release); }
  std::atomic<bool> published{false};
};

/// What dds_write takes and dds_take fills on a raw topic (dds_writecdr / dds_takecdr are the
/// paths the transport uses; these keep the plain calls working too).
struct RawSample {
  std::vector<std::uint8_t> bytes;
};

/// A new sertype named `dds_type_name` ("geometry_msgs::msg::dds_::PoseStamped_"). `xcdr2`: also
/// accept XCDR2 data (RSOI's own appendable types, for `rsoi topic hz`); ROS 2 is XCDR1 only.
/// Ownership passes to dds_create_topic_sertype.
ddsi_sertype* CreateRawSertype(const std::string& dds_type_name, bool xcdr2 = false);

/// A serdata of `type` holding a copy of `size` bytes (encapsulation header included), with one
/// reference, for dds_writecdr (which takes it).
RawSerdata* MakeSerdata(const ddsi_sertype* type, const std::uint8_t* data, std::size_t size);

/// The bytes of a serdata dds_takecdr returned on a raw topic.
inline std::span<const std::uint8_t> Bytes(const ddsi_serdata* d) {
  const auto* r = static_cast<const RawSerdata*>(d);
  (void)r->published.load(std::memory_order_acquire);  // see RawSerdata::Publish
  return {r->buf.data(), r->size};
}

/// The raw topic `name` of type `dds_type_name` on `participant` (< 0: Cyclone's error).
dds_entity_t CreateRawTopic(dds_entity_t participant, const std::string& name, const std::string& dds_type_name,
                            bool xcdr2 = false);

}  // namespace rsoi::framework::ros2dds
