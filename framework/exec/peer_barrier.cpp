#include "exec/peer_barrier.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

#include <fmt/ranges.h>
#include <spdlog/spdlog.h>
#include <rsoi/msg/mode.hpp>

#include "common/text.hpp"
#include "exec/wall_clock.hpp"

namespace rsoi::framework {

PeerBarrier::PeerBarrier(RemoteTransport& transport, std::vector<std::string> processes, std::string self)
    : self_(std::move(self)) {
  for (auto& p : processes) {
    if (p != self_ && std::find(peers_.begin(), peers_.end(), p) == peers_.end()) peers_.push_back(std::move(p));
  }
  // Reliable and transient-local: a process that starts later still hears who announced before
  // it. The history holds one announcement per process (the topic has no key).
  QosDecl qos;
  qos.history = std::max<std::size_t>(8, 2 * (peers_.size() + 1));
  qos.writer.durability = qos.reader.durability = Durability::kTransientLocal;
  const std::string type(msg::ModeAck::kTypeName);
  writer_ = transport.CreateWriter(kTopic, type, 1, qos);
  reader_ = transport.CreateReader(kTopic, type, 1, qos);
  reader_->SetClock(&zero_);
}

void PeerBarrier::Take() {
  msg::ModeAck hello;
  rsoi::detail::SampleInfo info;
  while (reader_->Pop(&hello, &info)) {
    const std::string& who = hello.header.frame_id;
    if (who == self_ || std::find(peers_.begin(), peers_.end(), who) == peers_.end()) continue;
    if (std::find(ready_.begin(), ready_.end(), who) == ready_.end()) ready_.push_back(who);
  }
}

bool PeerBarrier::Wait(double timeout_s, const std::function<bool()>& stopping, const std::function<bool()>& matched) {
  timeout_s_ = timeout_s;
  msg::ModeAck hello;
  hello.header.frame_id = self_;
  hello.mode = "ready";
  hello.success = true;
  hello.message = "process " + self_ + " configured and active, its connections matched";
  if (timeout_s <= 0 || peers_.empty()) {
    writer_->Push(&hello, 0);
    return true;
  }
  waited_ = true;
  const std::int64_t t0 = WallNs();
  const std::int64_t limit = t0 + static_cast<std::int64_t>(timeout_s * 1e9);
  bool said = false;
  bool announced = false;
  // First this process's own ends find their peers, then it says so: so that when every process
  // has said so, each one's readers already listen to the others' writers (a process that starts
  // writing sooner would lose its first samples to a reader that has not matched it yet).
  while (true) {
    if (!announced && (matched_ = matched())) {
      writer_->Push(&hello, 0);
      announced = true;
    }
    Take();
    if (announced && ready_.size() == peers_.size()) break;
    const std::int64_t now = WallNs();
    if (now >= limit || stopping()) break;
    if (!said && now - t0 > 1'000'000'000) {
      said = true;
      spdlog::info("waiting for the other process(es) of the deployment: {}", QuotedList(peers_));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (!announced) writer_->Push(&hello, 0);  // late peers then need not wait for this one
  waited_s_ = static_cast<double>(WallNs() - t0) * 1e-9;
  if (announced && ready_.size() == peers_.size()) return true;
  if (!stopping()) {
    std::vector<std::string> missing;
    for (const auto& p : peers_) {
      if (std::find(ready_.begin(), ready_.end(), p) == ready_.end()) missing.push_back(p);
    }
    if (!missing.empty()) {
      spdlog::warn(
          "no word from process(es) {} within {:g} s (--wait-peers); starting without them: inputs they feed "
          "stay without data (a robot holds still) until they come",
          QuotedList(missing), timeout_s);
    } else {
      spdlog::warn(
          "every process is ready but not every connection of this one matched within {:g} s (--wait-peers); "
          "starting: the first samples of those connections may be lost",
          timeout_s);
    }
  }
  return false;
}

nlohmann::json PeerBarrier::Summary() const {
  nlohmann::json missing = nlohmann::json::array();
  for (const auto& p : peers_) {
    if (std::find(ready_.begin(), ready_.end(), p) == ready_.end()) missing.push_back(p);
  }
  return {{"waited_for", peers_},    {"ready", ready_},
          {"missing", missing},      {"connections_matched", matched_ || !waited_},
          {"timeout_s", timeout_s_}, {"waited_s", waited_ ? waited_s_ : 0.0}};
}

}  // namespace rsoi::framework
