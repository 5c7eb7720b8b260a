// The bridge's configuration (checks the JSON Schema cannot express) and its end-of-run report.
#include <cmath>
#include <fstream>

#include "bridge.hpp"

namespace rsoi::igtl_bridge {
namespace {

// Input ports in Device order, and their default device names.
constexpr const char* kOutPorts[] = {"pose",    "pose_2", "transform", "transform_2", "image",
                                     "image_2", "cloud",  "contact",   "estimate",    "mode_ack"};
constexpr const char* kDefaultDevices[] = {"Pose",   "Pose2", "Transform", "Transform2", "Image",
                                           "Image2", "Cloud", "Contact",   "Palpations", "Mode"};

Eigen::Isometry3d RigidMatrix(const Config& config, const char* key) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  if (!config.Has(key)) return t;
  const std::vector<Config> rows = config.Get<std::vector<Config>>(key);
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    const std::vector<double> row = rows.at(static_cast<std::size_t>(r)).As<std::vector<double>>();
    for (int c = 0; c < 4; ++c) m(r, c) = row.at(static_cast<std::size_t>(c));
  }
  const Eigen::Matrix3d rot = m.topLeftCorner<3, 3>();
  const double off = (rot.transpose() * rot - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > 1e-6 || rot.determinant() < 0 || m.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
    config.Fail(key,
                "expected a rigid transform (orthonormal rotation with determinant +1, last row [0, 0, 0, 1]; "
                "translation in mm), got a matrix whose rotation is off orthonormal by " +
                    std::to_string(off) + (rot.determinant() < 0 ? " and mirrors (determinant < 0)" : ""));
  }
  t.matrix() = m;
  return t;
}

std::string DeviceName(const Config& devices, const std::string& port, const std::string& fallback) {
  const std::string name = devices.Get<std::string>(port, fallback);
  if (name.empty() || name.size() > 20) {
    devices.Fail(port, "expected a device name of 1 to 20 characters (OpenIGTLink's limit), got \"" + name + "\"");
  }
  return name;
}

}  // namespace

CallbackReturn OpenIgtLinkBridge::OnConfigure(const Config& config) {
  Settings s;
  s.server = config.Get<std::string>("role", "server") == "server";
  s.host = config.Get<std::string>("host", "127.0.0.1");
  s.port = config.Get<int>("port", 18944);
  if (!s.server && s.port == 0) config.Fail("port", "expected the server's port (1-65535) in the client role, got 0");
  s.max_clients = config.Get<int>("max_clients", 8);
  s.reconnect_s = config.Get<double>("reconnect_s", 1.0);
  s.max_body_bytes = config.Get<std::uint64_t>("max_body_bytes", 1u << 20);
  s.client_image_queue = static_cast<std::size_t>(config.Get<int>("client_image_queue", 2));
  s.client_queue = static_cast<std::size_t>(config.Get<int>("client_queue", 1024));
  s.max_cloud_points = static_cast<std::size_t>(config.Get<int>("max_cloud_points", 200000));
  s.cloud_as_point = config.Get<std::string>("cloud_as", "polydata") == "point";
  s.contact_as_string = config.Get<std::string>("contact_as", "point") == "string";
  s.estimate_as_string = config.Get<std::string>("estimate_as", "point") == "string";
  s.k_min = config.Get<double>("k_min", 0.0);
  s.k_max = config.Get<double>("k_max", 1.0);
  if (!(s.k_max > s.k_min)) config.Fail("k_max", "expected k_max > k_min (" + std::to_string(s.k_min) + ")");
  s.stiffness_units = config.Get<std::string>("stiffness_units", "");
  const std::vector<double> spacing = config.Get<std::vector<double>>("image_spacing_mm", {1.0, 1.0, 1.0});
  for (int i = 0; i < 3; ++i) s.image_spacing_mm[i] = spacing.at(static_cast<std::size_t>(i));
  s.robot_to_ras = RigidMatrix(config, "robot_to_ras");
  const Config devices = config.Get<Config>("devices", Config());
  s.devices.clear();
  for (int i = 0; i < 10; ++i) s.devices.push_back(DeviceName(devices, kOutPorts[i], kDefaultDevices[i]));
  s.palpation_model_device = DeviceName(devices, "estimate_model", "StiffnessModel");
  const Config receive = config.Get<Config>("receive", Config());
  s.receive_devices = {receive.Get<std::string>("received_transform", "*"),
                       receive.Get<std::string>("received_transform_2", "")};
  s.command_device = config.Get<std::string>("command_device", "");
  s.mode_commands.clear();
  const Config commands = config.Get<Config>("mode_commands", Config());
  for (const std::string& text : commands.Keys()) s.mode_commands[text] = commands.Get<std::string>(text);
  s_ = std::move(s);

  handoff_depth_ = static_cast<std::size_t>(config.Get<int>("handoff_depth", 4096));
  wait_for_clients_ = config.Get<int>("wait_for_clients", 0);
  wait_timeout_s_ = config.Get<double>("wait_timeout_s", 10.0);
  await_input_s_ = config.Get<double>("await_input_s", 0.0);
  flush_s_ = config.Get<double>("flush_s", 0.5);
  wall_stamps_ = config.Get<std::string>("timestamps", "wall") == "wall";
  use_stiffness_index_ = config.Get<std::string>("stiffness_field", "stiffness") == "stiffness_index";
  const std::string frame = config.Get<std::string>("robot_frame_id", "robot");
  received_value_ = msg::Transform{};
  received_value_.header.frame_id = frame;
  received_value_.child_frame_id.reserve(32);  // device names are at most 20 characters: no allocation on the tick
  command_value_ = msg::ModeCommand{};
  command_value_.mode.reserve(kTextCapacity);
  return CallbackReturn::kSuccess;
}

// One log line (a warning when anything was dropped) and <output>/openigtlink_<instance>.json.
void OpenIgtLinkBridge::Report() {
  const Counters& c = *counters_;
  struct Row {
    const char* name;
    std::uint64_t value;
  };
  const Row rows[] = {{"port", static_cast<std::uint64_t>(port_)},
                      {"clients_connected", c.clients_connected},
                      {"clients_closed", c.clients_closed},
                      {"clients_refused", c.clients_refused},
                      {"sent_transform", c.sent_transform},
                      {"sent_image", c.sent_image},
                      {"sent_polydata", c.sent_polydata},
                      {"sent_point", c.sent_point},
                      {"sent_string", c.sent_string},
                      {"sent_status", c.sent_status},
                      {"bytes_sent", c.bytes_sent},
                      {"image_drops", c.image_drops},
                      {"message_drops", c.message_drops},
                      {"handoff_drops", c.handoff_drops},
                      {"incoming_drops", c.incoming_drops},
                      {"unsent_images", c.unsent_images},
                      {"unsent_messages", c.unsent_messages},
                      {"oversize_clouds", c.oversize_clouds},
                      {"bad_inputs", c.bad_inputs},
                      {"received_transform", c.received_transform},
                      {"received_string", c.received_string},
                      {"unmapped_strings", c.unmapped_strings},
                      {"queries", c.queries},
                      {"bad_crc", c.bad_crc},
                      {"oversize", c.oversize},
                      {"unknown_type", c.unknown_type},
                      {"truncated", c.truncated},
                      {"bad_body", c.bad_body},
                      {"warnings", c.warnings}};
  std::string json = "{";
  for (const Row& r : rows)
    json += std::string(json.size() > 1 ? ", " : "") + "\"" + r.name + "\": " + std::to_string(r.value);
  json += "}";
  const std::uint64_t drops =
      c.image_drops + c.message_drops + c.handoff_drops + c.incoming_drops + c.unsent_images + c.unsent_messages;
  Log(drops > 0 ? LogLevel::kWarn : LogLevel::kInfo,
      std::to_string(c.clients_connected.load()) + " peer(s); sent " + std::to_string(c.sent_transform.load()) +
          " TRANSFORM, " + std::to_string(c.sent_image.load()) + " IMAGE, " + std::to_string(c.sent_polydata.load()) +
          " POLYDATA, " + std::to_string(c.sent_point.load()) + " POINT, " + std::to_string(c.sent_string.load()) +
          " STRING; received " + std::to_string(c.received_transform.load()) + " TRANSFORM; dropped " +
          std::to_string(c.image_drops.load()) + " image(s) and " + std::to_string(c.message_drops.load()) +
          " other message(s) to slow peers, " + std::to_string(c.handoff_drops.load()) +
          " at the tick hand-off; counters: " + json);
  std::ofstream(OutputPath("openigtlink_" + instance_id() + ".json")) << json << "\n";
}

}  // namespace rsoi::igtl_bridge
