#pragma once
/// @file
/// The interface between the execution layer and a transport that leaves the process (DDS). The
/// exec layer wires a connection whose other end is in another process to a RemoteWriter or a
/// RemoteReader made by a Transport; it never sees the middleware's headers or types.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "manifest/manifest.hpp"
#include "rsoi/msg/mode.hpp"
#include "rsoi/ports.hpp"
#include "transport/handoff.hpp"

namespace rsoi::framework {

/// Counters of one end of a remote connection, for the run summary.
struct RemoteStats {
  std::uint64_t written = 0;          ///< writer: samples handed to the middleware
  std::uint64_t write_errors = 0;     ///< writer: samples the middleware refused
  std::uint64_t queue_drops = 0;      ///< writer: samples dropped on the tick, the hand-off queue full
  std::uint32_t queue_slots = 0;      ///< writer: the hand-off queue's slots (0: written on the tick)
  std::uint64_t read = 0;             ///< reader: samples taken
  std::uint64_t deadline_missed = 0;  ///< reader: requested-deadline-missed events
  std::uint64_t peers_lost = 0;       ///< reader: times the last live writer went away
  std::uint64_t stale_events = 0;     ///< reader: times the input went stale
  /// reader: samples its writers wrote that it never delivered — gaps in a writer's sequence
  /// numbers (overwritten in the reader's keep-last history before they were taken, or lost on
  /// a best-effort link) plus, on a latest connection, samples replaced by a newer one
  std::uint64_t lost = 0;
  /// reader: samples its writers wrote before the first one this reader took from them (written
  /// before it matched, or taken by no one: not counted lost)
  std::uint64_t before_first = 0;
  std::uint32_t matched = 0;  ///< current number of matched peers
};

/// The writing end of a connection whose reader is in another process (or on another host).
/// Push is called on the tick: with Handoff::kThread it only copies the value into the writer's
/// hand-off queue (handoff.hpp), and the transport's publisher thread writes it.
class RemoteWriter : public rsoi::detail::ChannelWriter {
 public:
  virtual RemoteStats stats() const = 0;
  /// At the end of a run, before the summary: waits (at most `timeout_ns`) until what the tick
  /// queued for the publisher thread is written, so that `written` counts it. Never on a tick.
  virtual void Flush(TimeNs /*timeout_ns*/) {}
};

/// The reading end of a connection whose writer is elsewhere. Received samples are stamped with
/// the reading process's clock on arrival, so max_age and staleness are measured locally.
class RemoteReader : public rsoi::detail::ChannelReader {
 public:
  /// The clock of the rate group that reads this input (set once, before the run).
  virtual void SetClock(const TimeNs* now) = 0;
  /// True when a Pop would return a sample (for on_input triggers).
  virtual bool HasUnread() = 0;
  /// Blocks until a Pop would return a sample or `timeout_ns` has passed; true when one is there.
  /// The executor's arrival groups (real clock) wait here instead of polling HasUnread.
  virtual bool WaitUnread(TimeNs timeout_ns) = 0;
  virtual RemoteStats stats() const = 0;
};

/// The deployment's coordination of modes across processes (DESIGN §6-7): every process hears
/// every mode request and reports, per request, what it did.
class ModeBus {
 public:
  virtual ~ModeBus() = default;
  /// Announces a request (header.frame_id: the origin process; header.seq: its request number).
  virtual void Request(const msg::ModeCommand& command) = 0;
  /// Reports this process's part of a mode change (header.frame_id: this process).
  virtual void Report(const msg::ModeAck& ack) = 0;
  /// Requests heard since the last call (including this process's own).
  virtual bool TakeRequest(msg::ModeCommand& command) = 0;
  /// Reports heard since the last call (including this process's own).
  virtual bool TakeReport(msg::ModeAck& ack) = 0;
};

/// A transport that carries connections between processes.
class RemoteTransport {
 public:
  virtual ~RemoteTransport() = default;
  /// Throws std::runtime_error naming the topic when the type has no wire format or the
  /// middleware refuses the entity.
  virtual std::unique_ptr<RemoteWriter> CreateWriter(const std::string& topic, const std::string& type_name,
                                                     int type_version, const QosDecl& qos) = 0;
  virtual std::unique_ptr<RemoteReader> CreateReader(const std::string& topic, const std::string& type_name,
                                                     int type_version, const QosDecl& qos) = 0;
  virtual std::unique_ptr<ModeBus> CreateModeBus() = 0;
  /// True when the type has a wire format on this transport.
  virtual bool Supports(const std::string& type_name, int type_version) const = 0;
};

}  // namespace rsoi::framework
