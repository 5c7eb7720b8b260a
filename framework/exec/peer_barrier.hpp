#pragma once
/// @file
/// The start of a deployment split over processes (the dissertation's "register / hello"): each
/// process, once its instances are configured and active, announces that it is ready and waits
/// until every other process of the manifest has too, so that the processes' clocks start within
/// discovery latency of each other and no process runs (and writes) for seconds before its peers
/// listen.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "transport/transport.hpp"

namespace rsoi::framework {

class PeerBarrier {
 public:
  /// `processes`: every process of the manifest; `self`: the one this runtime runs.
  PeerBarrier(RemoteTransport& transport, std::vector<std::string> processes, std::string self);

  /// Announces this process and waits until every other process announced itself and then until
  /// `matched()` (this process's connection ends have found their peers, so that the first samples
  /// are not written before anyone listens), or until `stopping()` turns true or `timeout_s`
  /// passed (0: does not wait). Returns true when both happened; on a timeout it logs what is
  /// missing and returns false (the run then starts anyway: a robot whose remote inputs have no
  /// data holds still).
  bool Wait(double timeout_s, const std::function<bool()>& stopping, const std::function<bool()>& matched);

  /// The report's "peers": whom this process waited for, who came, and how long it took.
  nlohmann::json Summary() const;

  /// The topic of the announcements (reliable, transient-local, in the deployment's partition).
  static constexpr const char* kTopic = "rsoi/runtime/ready";

 private:
  void Take();

  std::unique_ptr<RemoteWriter> writer_;
  std::unique_ptr<RemoteReader> reader_;
  std::vector<std::string> peers_;  ///< the other processes
  std::vector<std::string> ready_;  ///< those heard, in order of arrival
  std::string self_;
  double timeout_s_ = 0;
  double waited_s_ = 0;
  bool waited_ = false;
  bool matched_ = false;
  TimeNs zero_ = 0;
};

}  // namespace rsoi::framework
