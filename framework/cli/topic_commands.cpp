// rsoi topic list | echo | hz: live DDS topics, RSOI's and ROS 2's alike, as `ros2 topic` shows
// them (names and types demangled; echo prints the fields from the message's description).
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "common/text.hpp"
#include "exec/deployment.hpp"
#include "rsoi/msg/inspect.hpp"
#include "rsoi/msg/text.hpp"
#include "rsoi/ros2/mapping.hpp"
#include "security/security.hpp"
#include "transport/dds/dds_transport.hpp"
#include "transport/ros2/topic_tools.hpp"

namespace rsoi::framework::cli {

namespace {

int Domain(std::optional<int> given) {
  if (given) return *given;
  if (const char* env = std::getenv("ROS_DOMAIN_ID"); env != nullptr && *env != '\0') return std::atoi(env);
  return 0;
}

/// The identity of --security DIR [--process P], checked before Cyclone sees it (none without
/// --security). Throws security::PkiError naming the file.
std::optional<ParticipantSecurity> Identity(const TopicArgs& a) {
  if (a.security.empty()) return std::nullopt;
  return security::ResolveDirectory(a.security, a.process, Domain(a.domain_id));
}

const ParticipantSecurity* Ptr(const std::optional<ParticipantSecurity>& s) { return s ? &*s : nullptr; }

/// The topic named on the command line, by ROS name or DDS name, waiting for discovery.
std::optional<DiscoveredTopic> Find(const TopicArgs& a, const ParticipantSecurity* security, std::ostream& err) {
  const auto topics = DiscoverTopics(Domain(a.domain_id), a.wait_s, security);
  std::vector<std::string> names;
  for (const auto& t : topics) {
    if (t.name == a.topic || t.dds_topic == a.topic) return t;
    names.push_back(t.name);
  }
  err << "error: no topic " << Quote(a.topic) << " on domain " << Domain(a.domain_id) << " (after "
      << fmt::format("{:g}", a.wait_s) << " s of discovery)" << DidYouMean(a.topic, names)
      << (names.empty() ? "; no topics seen (is the publisher running, on this domain and CYCLONEDDS_URI?)"
                        : "; topics: " + QuotedList(names))
      << (security == nullptr ? " (the topics of a secured deployment (DDS Security) are seen only with --security DIR)"
                              : "")
      << "\n";
  return std::nullopt;
}

}  // namespace

int TopicList(const TopicArgs& a, std::ostream& out, std::ostream& err) {
  try {
    const auto identity = Identity(a);
    const auto topics = DiscoverTopics(Domain(a.domain_id), a.wait_s, Ptr(identity));
    if (a.json) {
      nlohmann::json list = nlohmann::json::array();
      for (const auto& t : topics) {
        list.push_back({{"name", t.name},
                        {"type", t.type},
                        {"dds_topic", t.dds_topic},
                        {"dds_type", t.dds_type},
                        {"ros2", t.ros2},
                        {"partitions", t.partitions},
                        {"publishers", t.publishers},
                        {"subscribers", t.subscribers}});
      }
      out << list.dump(2) << "\n";
      return 0;
    }
    for (const auto& t : topics) {
      std::string where;
      if (!t.ros2) where = t.partitions.empty() ? " (DDS)" : " (DDS, partition " + t.partitions.front() + ")";
      out << fmt::format("{} [{}]{}  {} pub, {} sub\n", t.name, t.type, where, t.publishers, t.subscribers);
    }
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kSetup);
  }
  return 0;
}

int TopicEcho(const TopicArgs& a, std::ostream& out, std::ostream& err) {
  try {
    const auto identity = Identity(a);
    const auto t = Find(a, Ptr(identity), err);
    if (!t) return static_cast<int>(ExitCode::kUsage);
    const int domain = Domain(a.domain_id);
    std::string line;
    if (t->ros2) {
      std::size_t part = 0;
      const ros2::Mapping* mapping = ros2::FindMappingByRosType(t->type, &part);
      const TypeOps* type =
          mapping ? msg::StandardTypeOps(FullTypeName(mapping->rsoi_type, mapping->rsoi_version)) : nullptr;
      if (type == nullptr) {
        err << "error: " << t->name << " is " << t->type
            << ", which has no RSOI mapping to print it with (rsoi topic hz counts it)\n";
        return static_cast<int>(ExitCode::kSetup);
      }
      std::unique_ptr<void, void (*)(void*)> value(type->create(), type->destroy);
      auto reader = CreateRawTopicReader(domain, *t, 100, Ptr(identity));
      std::vector<std::uint8_t> bytes;
      for (std::uint64_t n = 0; (a.limit == 0 || n < a.limit) && reader->Next(bytes, a.timeout_s);) {
        try {
          ros2::CdrReader cdr(bytes.data(), bytes.size());
          mapping->decode(cdr, part, 0, value.get());
        } catch (const std::exception& e) {
          err << "warning: a sample that does not decode as " << t->type << ": " << e.what() << "\n";
          continue;
        }
        line.clear();
        msg::AppendJson(*type, value.get(), line);
        out << line << "\n" << std::flush;
        ++n;
      }
      return 0;
    }
    // RSOI's own topics: read through the DDS transport, which knows their wire types.
    const auto slash = t->type.rfind('/');
    const TypeOps* type = slash == std::string::npos ? nullptr : msg::StandardTypeOps(t->type);
    if (type == nullptr) {
      err << "error: " << t->name << " is " << t->dds_type << ", which RSOI cannot print (rsoi topic hz counts it)\n";
      return static_cast<int>(ExitCode::kSetup);
    }
    auto transport = CreateDdsTransport(domain, t->partitions.empty() ? std::string() : t->partitions.front(),
                                        Handoff::kThread, Ptr(identity));
    QosDecl qos;
    qos.history = 100;
    auto reader =
        transport->CreateReader(t->dds_topic, t->type.substr(0, slash), std::stoi(t->type.substr(slash + 1)), qos);
    TimeNs zero = 0;
    reader->SetClock(&zero);
    std::unique_ptr<void, void (*)(void*)> value(type->create(), type->destroy);
    rsoi::detail::SampleInfo info;
    const auto give_up = [&] { return std::chrono::steady_clock::now() + std::chrono::duration<double>(a.timeout_s); };
    auto deadline = give_up();
    for (std::uint64_t n = 0; a.limit == 0 || n < a.limit;) {
      if (!reader->Pop(value.get(), &info)) {
        if (std::chrono::steady_clock::now() > deadline) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      line.clear();
      msg::AppendJson(*type, value.get(), line);
      out << line << "\n" << std::flush;
      ++n;
      deadline = give_up();
    }
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kSetup);
  }
  return 0;
}

int TopicHz(const TopicArgs& a, std::ostream& out, std::ostream& err) {
  try {
    const auto identity = Identity(a);
    const auto t = Find(a, Ptr(identity), err);
    if (!t) return static_cast<int>(ExitCode::kUsage);
    auto reader = CreateRawTopicReader(Domain(a.domain_id), *t, 1000, Ptr(identity));
    using Clock = std::chrono::steady_clock;
    std::vector<double> gaps;  // the last `window` inter-arrival times
    std::vector<std::uint8_t> bytes;
    auto last = Clock::time_point{};
    auto next_report = Clock::now() + std::chrono::seconds(1);
    std::uint64_t reports = 0;
    const auto end = Clock::now() + std::chrono::duration<double>(a.duration_s > 0 ? a.duration_s : 1e9);
    while (Clock::now() < end && (a.limit == 0 || reports < a.limit)) {
      if (reader->Next(bytes, 0.05)) {
        const auto now = Clock::now();
        if (last != Clock::time_point{}) {
          gaps.push_back(std::chrono::duration<double>(now - last).count());
          if (gaps.size() > a.window) gaps.erase(gaps.begin());
        }
        last = now;
      }
      if (Clock::now() < next_report) continue;
      next_report += std::chrono::seconds(1);
      if (gaps.empty()) {
        out << "no new messages\n" << std::flush;
        continue;
      }
      double sum = 0, lo = gaps.front(), hi = gaps.front();
      for (double g : gaps) {
        sum += g;
        lo = std::min(lo, g);
        hi = std::max(hi, g);
      }
      const double mean = sum / static_cast<double>(gaps.size());
      double var = 0;
      for (double g : gaps) var += (g - mean) * (g - mean);
      out << fmt::format("average rate: {:.3f}\n\tmin: {:.3f}s max: {:.3f}s std dev: {:.5f}s window: {}\n", 1.0 / mean,
                         lo, hi, std::sqrt(var / static_cast<double>(gaps.size())), gaps.size() + 1)
          << std::flush;
      ++reports;
    }
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return static_cast<int>(ExitCode::kSetup);
  }
  return 0;
}

}  // namespace rsoi::framework::cli
