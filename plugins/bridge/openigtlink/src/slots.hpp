#pragma once
// What crosses between the tick and the network thread: fixed-size slots (no allocation when
// filled; big payloads travel as the shared immutable buffers the ports already carry), the
// bridge's settings (immutable once the network thread runs) and its counters.
#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include <rsoi/msg/all.hpp>

namespace rsoi::igtl_bridge {

/// What a slot from the tick asks the network thread to send.
enum class OutKind : std::uint8_t { kTransform, kImage, kCloud, kContact, kPalpation, kMode };
enum class Encoding : std::uint8_t { kRgb8, kMono8, kMono16 };

inline constexpr std::size_t kTextCapacity = 128;

/// One value from the tick. Geometry is in the robot frame, SI (the network thread converts).
struct Outgoing {
  OutKind kind = OutKind::kTransform;
  std::uint8_t device = 0;  ///< index into Settings::devices
  TimeNs stamp = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();            ///< m
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  ///< transform / pose only
  // kImage
  std::shared_ptr<const std::vector<std::uint8_t>> pixels;
  std::uint32_t width = 0, height = 0, stride = 0;
  Encoding encoding = Encoding::kRgb8;
  // kCloud
  std::shared_ptr<const msg::PointCloudData> cloud;
  // kContact, kPalpation
  double value = 0.0;  ///< normal force (N) or stiffness
  std::uint32_t index = 0;
  // kMode: ModeAck text and success
  bool ok = true;
  std::array<char, kTextCapacity> text{};
};

enum class InKind : std::uint8_t { kTransform, kModeCommand };

/// One value from a peer, for the tick to publish. Geometry already in the robot frame, SI.
struct Incoming {
  InKind kind = InKind::kTransform;
  std::uint8_t port = 0;  ///< received_transform (0) or received_transform_2 (1)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  std::array<char, 21> device{};  ///< IGTL device names are at most 20 characters
  std::array<char, kTextCapacity> mode{};
};

/// The validated configuration.
struct Settings {
  bool server = true;
  std::string host = "127.0.0.1";
  int port = 18944;
  int max_clients = 8;
  double reconnect_s = 1.0;
  std::uint64_t max_body_bytes = 1 << 20;
  std::size_t client_image_queue = 2;
  std::size_t client_queue = 1024;
  std::size_t max_cloud_points = 200000;
  bool cloud_as_point = false;
  bool contact_as_string = false;
  bool estimate_as_string = false;
  double k_min = 0.0, k_max = 1.0;
  std::string stiffness_units;
  std::array<double, 3> image_spacing_mm{1.0, 1.0, 1.0};
  Eigen::Isometry3d robot_to_ras = Eigen::Isometry3d::Identity();  ///< translation in mm
  std::vector<std::string> devices;                                ///< by Outgoing::device
  std::string palpation_model_device = "StiffnessModel";
  std::array<std::string, 2> receive_devices{"*", ""};  ///< TRANSFORM device per output port
  std::string command_device;                           ///< "" : STRING commands from any device
  std::map<std::string, std::string> mode_commands;     ///< STRING text -> mode
};

/// Counters of one run, written by the network thread (and the tick for handoff drops).
struct Counters {
  std::atomic<std::uint64_t> clients_connected{0}, clients_closed{0}, clients_refused{0};
  std::atomic<std::uint64_t> sent_transform{0}, sent_image{0}, sent_polydata{0}, sent_point{0}, sent_string{0},
      sent_status{0}, bytes_sent{0};
  std::atomic<std::uint64_t> image_drops{0}, message_drops{0}, handoff_drops{0}, incoming_drops{0}, oversize_clouds{0},
      bad_inputs{0}, unsent_images{0}, unsent_messages{0};
  std::atomic<std::uint64_t> received_transform{0}, received_string{0}, mode_commands{0}, unmapped_strings{0},
      queries{0};
  std::atomic<std::uint64_t> bad_crc{0}, oversize{0}, unknown_type{0}, truncated{0}, bad_body{0}, warnings{0};
};

}  // namespace rsoi::igtl_bridge
