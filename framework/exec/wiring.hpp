#pragma once
/// @file
/// Connection wiring: every connection end and every ROS 2 endpoint of this process attached to
/// its port, and the channels and transports that carry them.

#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "exec/local_instances.hpp"
#include "manifest/manifest.hpp"
#include "transport/intra/channel.hpp"
#include "transport/ros2/ros2_transport.hpp"
#include "transport/transport.hpp"

namespace rsoi::framework {

/// Which network a process's remote ends use: the manifest's, or the command line's overrides.
struct NetworkOptions {
  std::optional<int> domain_id;                 ///< overrides the manifest's domain_id
  std::optional<std::string> partition;         ///< overrides the manifest's partition
  std::optional<ParticipantSecurity> security;  ///< set: the participants are secured (DDS Security)
};

/// Wires the connections of a validated manifest for one process:
/// - both ends here and transport "intra": one IntraChannel (the writer's type; queue or latest);
/// - an end here and transport "dds" or the other end in another process: a DDS writer (one per
///   output port and topic) or reader from the one RSOI DDS transport of this process;
/// - each `ros2` entry whose port is here: a writer or reader of the ROS 2 transport.
/// Owns the channels, the remote ends and the transports, and destroys them in that order.
class Wiring {
 public:
  /// Throws SetupError naming the connection's pointer when an end cannot be made.
  Wiring(const ValidatedDeployment& v, const LocalInstances& local, Component& runtime, const std::string& process,
         const NetworkOptions& network);
  ~Wiring();
  Wiring(const Wiring&) = delete;
  Wiring& operator=(const Wiring&) = delete;

  /// Per connection: its intra-process channel (nullptr: not intra here), its DDS writer and its
  /// DDS reader in this process (nullptr: none here).
  IntraChannel* channel(std::size_t connection) const { return channels_[connection].get(); }
  RemoteWriter* remote_writer(std::size_t connection) const { return remote_writer_of_[connection]; }
  RemoteReader* remote_reader(std::size_t connection) const { return remote_reader_of_[connection]; }
  /// Per `ros2` entry (nullptr: the other direction, or its port is in another process).
  RemoteWriter* ros2_writer(std::size_t entry) const { return ros2_writers_[entry].get(); }
  RemoteReader* ros2_reader(std::size_t entry) const { return ros2_readers_[entry].get(); }

  /// The RSOI DDS transport (nullptr: this process needs none).
  RemoteTransport* transport() const { return transport_.get(); }
  /// True when every remote end of this process (DDS connections) has matched a peer: a sample
  /// written from now on reaches the other side.
  bool RemoteEndsMatched() const;
  int domain_id() const { return domain_id_; }
  const std::string& partition() const { return partition_; }
  /// The identity certificate of the secured participants ("" : not secured).
  const std::string& identity() const { return identity_; }
  /// The ROS 2 transport (nullptr: no ROS 2 endpoint here) and its domain.
  Ros2Transport* ros2() const { return ros2_.get(); }
  int ros2_domain() const { return ros2_domain_; }

  /// The report's "connections" (those with an end here) and ROS 2 "endpoints".
  /// At the end of a run: what the ticks queued for the publisher threads is written first, so
  /// that the summary's `samples` of a remote writer counts it (at most `timeout_ns` each).
  void FlushRemoteWriters(TimeNs timeout_ns);
  nlohmann::json ConnectionsSummary() const;
  nlohmann::json Ros2Summary() const;

 private:
  bool LocalEnd(const Endpoint& e, const Endpoint& other) const;
  void WireConnections(Component& runtime, const std::string& process, const NetworkOptions& network);
  void WireRemote(const ConnectionDecl& c, bool from_local, bool to_local);
  void WireRos2(const NetworkOptions& network);

  const ValidatedDeployment& v_;
  const LocalInstances& local_;
  int domain_id_ = 0;
  std::string partition_;
  std::string identity_;
  std::string permissions_;
  std::unique_ptr<RemoteTransport> transport_;  // before every remote end, destroyed after them
  std::vector<std::unique_ptr<RemoteWriter>> remote_writers_;
  std::map<std::string, RemoteWriter*> writer_by_port_topic_;  // "inst.port@topic"
  std::vector<std::unique_ptr<RemoteReader>> remote_readers_;
  std::vector<RemoteWriter*> remote_writer_of_;  // per connection
  std::vector<RemoteReader*> remote_reader_of_;  // per connection
  int ros2_domain_ = 0;
  std::unique_ptr<Ros2Transport> ros2_;                      // before its ends, destroyed after them
  std::vector<std::unique_ptr<RemoteWriter>> ros2_writers_;  // per `ros2` entry
  std::vector<std::unique_ptr<RemoteReader>> ros2_readers_;  // per `ros2` entry
  std::vector<std::unique_ptr<IntraChannel>> channels_;      // per connection
};

/// Whether a process needs the RSOI DDS transport: a dds connection with an end here, or modes
/// coordinated between processes.
bool NeedsTransport(const ValidatedDeployment& v, const std::string& process);

}  // namespace rsoi::framework
