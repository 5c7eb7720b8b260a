// Stage 3 for the manifest's `ros2` section: each entry names a typed port whose type has a
// ROS 2 mapping, a valid ROS topic name, and QoS the known peer (a dVRK's CRTK interface) would
// match; a subscribed input has no other source.
#include <map>
#include <regex>
#include <set>

#include <fmt/format.h>

#include "common/text.hpp"
#include "manifest/manifest.hpp"
#include "rsoi/ros2/mapping.hpp"

namespace rsoi::framework::detail {

namespace {

/// Why a ROS 2 topic name is invalid ("" when it is valid), after rcl's topic-name rules
/// (rcl_validate_topic_name): '/'-separated tokens of letters, digits and '_', none empty, none
/// starting with a digit; no substitutions ('~', '{}') here, as the name is used as written.
std::string InvalidRosName(const std::string& name) {
  if (name.find_first_of("~{}") != std::string::npos) return "'~' and '{...}' substitutions are not supported";
  const std::string full = name[0] == '/' ? name : "/" + name;
  if (full.size() > 1 && full.back() == '/') return "it ends with '/'";
  if (full.find("//") != std::string::npos) return "it has an empty token ('//')";
  for (std::size_t i = 0; i < full.size(); ++i) {
    const char c = full[i];
    const bool ok = c == '/' || c == '_' || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
    if (!ok) return "it has the character " + Quote(std::string(1, c));
    if (c >= '0' && c <= '9' && full[i - 1] == '/') return "a token starts with a digit";
  }
  if (full == "/") return "it names no topic";
  return "";
}

std::string MappedTypes() {
  std::vector<std::string> names;
  for (const auto& m : ros2::Mappings()) names.push_back(FullTypeName(m.rsoi_type, m.rsoi_version));
  return QuotedList(names, 32);
}

/// What a dVRK's CRTK interface does with a topic (interop.md §3): it subscribes to commands
/// (RELIABLE, keep-last 1) and publishes state (RELIABLE; operating_state latched).
struct KnownPeer {
  bool subscribes = false;  ///< the peer reads it (so RSOI writes)
  bool latched = false;     ///< the peer's writer is TRANSIENT_LOCAL
  std::string_view ros_type;
};

std::optional<KnownPeer> CrtkPeer(const std::string& full) {
  static const std::regex command(
      R"(^/[A-Za-z_][A-Za-z0-9_]*(/(body|spatial|local))?/(servo|move)_(cp|jp|jr|jf|cf|cs)$)");
  static const std::regex state_command(R"(^/[A-Za-z_][A-Za-z0-9_]*/state_command$)");
  static const std::regex measured(
      R"(^/[A-Za-z_][A-Za-z0-9_]*(/(body|spatial|local))?/(measured|setpoint)_(cp|cv|cf|js)$)");
  static const std::regex operating(R"(^/[A-Za-z_][A-Za-z0-9_]*/operating_state$)");
  auto suffix_type = [](const std::string& n) -> std::string_view {
    if (n.ends_with("_cp")) return "geometry_msgs/msg/PoseStamped";
    if (n.ends_with("_cv")) return "geometry_msgs/msg/TwistStamped";
    if (n.ends_with("_cf")) return "geometry_msgs/msg/WrenchStamped";
    if (n.ends_with("_js") || n.ends_with("_jp") || n.ends_with("_jr") || n.ends_with("_jf")) {
      return "sensor_msgs/msg/JointState";
    }
    return "";
  };
  if (std::regex_match(full, state_command)) return KnownPeer{true, false, "crtk_msgs/msg/StringStamped"};
  if (std::regex_match(full, operating)) return KnownPeer{false, true, "crtk_msgs/msg/OperatingState"};
  if (std::regex_match(full, command)) return KnownPeer{true, false, suffix_type(full)};
  if (std::regex_match(full, measured)) return KnownPeer{false, false, suffix_type(full)};
  return std::nullopt;
}

}  // namespace

void CheckRos2Endpoints(const Manifest& m, const std::vector<const PluginInfo*>& plugin_of,
                        const std::set<std::string>& connected_inputs, Diagnostics& out) {
  auto fail = [&](const std::string& pointer, const std::string& message) {
    out.push_back(Error(m.file, pointer, message));
  };
  std::map<std::string, std::size_t> subscribed;  // input -> first entry
  std::set<std::string> published;                // "port@topic"
  for (const auto& e : m.ros2) {
    const std::string at = e.Pointer();
    const InstanceDecl* inst = m.FindInstance(e.port.instance);
    if (inst == nullptr) {
      const auto ids = m.InstanceIds();
      fail(at + "/port", "unknown instance " + Quote(e.port.instance) + " in " + Quote(e.port.ToString()) +
                             DidYouMean(e.port.instance, ids) + "; instances: " + QuotedList(ids));
      continue;
    }
    const PluginInfo* info = plugin_of[inst->index];
    if (info == nullptr) continue;  // unknown plugin: reported at the instance
    const PortInfo* port = info->FindPort(e.port.port);
    if (port == nullptr) {
      const auto ports = info->PortNames();
      fail(at + "/port", Quote(inst->id) + " (" + info->name + ") has no port " + Quote(e.port.port) +
                             DidYouMean(e.port.port, ports) + "; its ports: " + QuotedList(ports));
      continue;
    }
    const bool input = port->direction == PortDirection::kInput;
    const std::string label = Quote(e.port.ToString());
    if (port->type == kAnyTypeName) {
      fail(at + "/port", label + " takes any type, so its ROS 2 type is unknown; connect a typed port instead");
      continue;
    }
    const auto slash = port->type.rfind('/');
    const std::string type_name = port->type.substr(0, slash);
    const int version = std::stoi(port->type.substr(slash + 1));
    const ros2::Mapping* mapping = ros2::FindMapping(type_name, version);
    if (mapping == nullptr) {
      fail(at + "/port",
           label + " is " + port->type + ", which has no ROS 2 mapping; types with one: " + MappedTypes());
      continue;
    }
    if (!e.qos_given_as_object && !Ros2QosProfile(e.qos_profile)) {
      const std::vector<std::string> profiles = {"default", "sensor_data", "latched"};
      fail(at + "/qos", "unknown ROS 2 QoS profile " + Quote(e.qos_profile) + DidYouMean(e.qos_profile, profiles) +
                            "; profiles: " + QuotedList(profiles) + ", or an object of explicit policies");
      continue;
    }
    if (const std::string why = InvalidRosName(e.topic); !why.empty()) {
      fail(at + "/topic", Quote(e.topic) + " is not a valid ROS 2 topic name: " + why +
                              "; ROS names are '/'-separated tokens of letters, digits and '_', none starting with a "
                              "digit, e.g. \"/PSM1/measured_cp\"");
      continue;
    }
    const std::string full = e.RosName();
    if (full == "/clock" && m.clock == ClockKind::kSim) {
      fail(at + "/topic",
           "\"/clock\" is the sim clock's own topic (a sim-clock deployment publishes "
           "rosgraph_msgs/msg/Clock there); choose another name");
      continue;
    }
    if (!input && e.max_age_s > 0) {
      fail(at + "/max_age",
           label + " is an output, published to " + Quote(full) + "; max_age applies to subscribed inputs only");
    }
    if (input) {
      if (connected_inputs.count(e.port.ToString()) != 0) {
        fail(at + "/port", label +
                               " is already fed by a connection; an input has one source: remove the "
                               "connection or this ROS 2 subscription");
      } else if (auto [it, fresh] = subscribed.emplace(e.port.ToString(), e.index); !fresh) {
        fail(at + "/port",
             label + " is subscribed already (/ros2/" + std::to_string(it->second) + "); an input has one source");
      }
    } else if (!published.insert(e.port.ToString() + "@" + full).second) {
      fail(at, label + " is published to " + Quote(full) + " twice; remove the repeated entry");
    }
    // The dVRK's CRTK interface: what it would never match.
    const auto peer = CrtkPeer(full);
    if (!peer) continue;
    const std::string ros_type(mapping->parts[0].type);
    if (!peer->ros_type.empty() && mapping->parts.size() == 1 && ros_type != peer->ros_type) {
      fail(at + "/port", fmt::format("{} is {} ({} in ROS 2), but a CRTK arm's {} is {}; connect a port of that type",
                                     label, port->type, ros_type, Quote(full), peer->ros_type));
    } else if (peer->subscribes && !input && e.qos.writer.reliability == Reliability::kBestEffort) {
      fail(at + "/qos", "a CRTK arm (dVRK) subscribes to " + Quote(full) +
                            " RELIABLE, which a BEST_EFFORT writer never matches; use \"qos\": \"default\"");
    } else if (!peer->subscribes && input && !peer->latched && e.qos.reader.durability == Durability::kTransientLocal) {
      fail(at + "/qos", "a CRTK arm (dVRK) publishes " + Quote(full) +
                            " VOLATILE, which a TRANSIENT_LOCAL reader never matches; use \"qos\": \"default\"");
    }
  }
}

void CheckRemoteInputs(const Manifest& m, const std::vector<const PluginInfo*>& plugin_of,
                       const std::set<std::string>& fed_inputs, Diagnostics& out) {
  for (const auto& inst : m.instances) {
    const PluginInfo* info = plugin_of[inst.index];
    if (info == nullptr) continue;  // unknown plugin: reported at the instance
    for (const auto& name : inst.remote_inputs) {
      const std::string at = inst.Pointer() + "/inputs/" + PointerToken(name) + "/remote_input";
      const auto inputs = info->PortNames(PortDirection::kInput);
      const PortInfo* port = info->FindPort(name);
      const std::string label = Quote(inst.id + "." + name);
      if (port == nullptr || port->direction != PortDirection::kInput) {
        out.push_back(Error(m.file, at,
                            (port == nullptr ? Quote(inst.id) + " (" + info->name + ") has no input " + Quote(name) +
                                                   DidYouMean(name, inputs)
                                             : label + " is an output") +
                                "; its inputs: " + QuotedList(inputs)));
        continue;
      }
      if (fed_inputs.count(inst.id + "." + name) != 0) {
        out.push_back(Error(m.file, at,
                            label + " is fed by a connection (or a ROS 2 subscription); a remote input takes "
                                    "none: remove \"remote_input\" or the connection"));
        continue;
      }
      const ros2::Mapping* mapping = nullptr;
      if (port->type != kAnyTypeName) {
        const auto slash = port->type.rfind('/');
        mapping = ros2::FindMapping(port->type.substr(0, slash), std::stoi(port->type.substr(slash + 1)));
      }
      if (mapping == nullptr || mapping->parts.size() != 1) {
        out.push_back(Error(m.file, at,
                            label + " is " + (port->type == kAnyTypeName ? std::string("of any type") : port->type) +
                                ", which clients cannot publish (they send the CDR of a one-message ROS 2 "
                                "mapping); types that can: " +
                                MappedTypes()));
      }
    }
  }
}

}  // namespace rsoi::framework::detail
