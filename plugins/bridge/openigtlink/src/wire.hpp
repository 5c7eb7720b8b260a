#pragma once
// RSOI values to OpenIGTLink messages and back, all through libOpenIGTLink's message classes
// (Pack / Unpack with CRC-64): the bridge writes no wire format of its own. Runs on the network
// thread only.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <igtlMessageHeader.h>

#include "slots.hpp"

namespace rsoi::igtl_bridge {

/// One packed message (header + body), shared by every client's send queue.
using Packed = std::shared_ptr<const std::vector<std::uint8_t>>;

/// A palpated point as the bridge shows it: a fiducial and a vertex of the stiffness model.
struct Palpation {
  std::uint32_t index = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< robot frame
  double stiffness = 0.0;
};

/// `stamp`: the header timestamp (ns since the epoch, or runtime time).
Packed PackTransform(const Settings& s, const std::string& device, TimeNs stamp, const Eigen::Vector3d& position_m,
                     const Eigen::Quaterniond& rotation);
/// nullptr when the image is inconsistent (stride, size).
Packed PackImage(const Settings& s, const std::string& device, const Outgoing& o);
/// POLYDATA: points in RAS mm, one vertex cell per point, RGBA point attribute when coloured.
Packed PackCloud(const Settings& s, const std::string& device, TimeNs stamp, const msg::PointCloudData& cloud);
/// POINT: one element per point of the cloud (grey unless coloured).
Packed PackCloudAsPoints(const Settings& s, const std::string& device, TimeNs stamp, const msg::PointCloudData& cloud);
Packed PackContactPoint(const Settings& s, const std::string& device, TimeNs stamp, const Eigen::Vector3d& position_m,
                        double force_n, std::uint32_t index);
/// POINT list of every palpation so far, named with its stiffness; and the same as a POLYDATA model.
Packed PackPalpationPoints(const Settings& s, const std::string& device, TimeNs stamp,
                           const std::vector<Palpation>& palpations);
Packed PackPalpationModel(const Settings& s, const std::string& device, TimeNs stamp,
                          const std::vector<Palpation>& palpations);
Packed PackString(const std::string& device, TimeNs stamp, const std::string& text);
Packed PackStatus(const std::string& device, TimeNs stamp, bool ok, const std::string& text);

/// The RAS position (mm) of a robot-frame point (m).
Eigen::Vector3d ToRasMm(const Settings& s, const Eigen::Vector3d& robot_m);
/// Green (k_min) to red (k_max) through yellow, as the stiffness map.
std::array<std::uint8_t, 3> StiffnessColour(const Settings& s, double k);

/// Outcome of decoding one received message body.
enum class Decoded : std::uint8_t { kOk, kBadCrc, kBadBody };

/// A TRANSFORM body (the header already unpacked): the matrix mapped back into the robot frame.
Decoded UnpackTransform(const Settings& s, igtl::MessageHeader* header, const std::vector<std::uint8_t>& body,
                        Eigen::Vector3d& position_m, Eigen::Quaterniond& rotation);
Decoded UnpackString(igtl::MessageHeader* header, const std::vector<std::uint8_t>& body, std::string& text);

}  // namespace rsoi::igtl_bridge
