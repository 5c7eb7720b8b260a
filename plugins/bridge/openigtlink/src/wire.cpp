#include "wire.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <igtlImageMessage.h>
#include <igtlPointMessage.h>
#include <igtlPolyDataMessage.h>
#include <igtlStatusMessage.h>
#include <igtlStringMessage.h>
#include <igtlTransformMessage.h>
#include <igtl_string.h>

namespace rsoi::igtl_bridge {
namespace {

void Stamp(igtl::MessageBase* m, const std::string& device, TimeNs stamp) {
  m->SetDeviceName(device.c_str());
  const auto ns = static_cast<std::uint64_t>(std::max<TimeNs>(stamp, 0));
  m->SetTimeStamp(static_cast<unsigned int>(ns / 1000000000u),
                  static_cast<unsigned int>((static_cast<double>(ns % 1000000000u) * 1e-9) * 4294967296.0));
}

Packed Finish(igtl::MessageBase* m) {
  m->Pack();
  const auto* p = static_cast<const std::uint8_t*>(m->GetPackPointer());
  return std::make_shared<const std::vector<std::uint8_t>>(p, p + m->GetPackSize());
}

void ToMatrix(const Eigen::Isometry3d& ras, igtl::Matrix4x4& m) {
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m[r][c] = static_cast<float>(ras.matrix()(r, c));
  }
}

}  // namespace

Eigen::Vector3d ToRasMm(const Settings& s, const Eigen::Vector3d& robot_m) {
  return s.robot_to_ras * (robot_m * 1000.0);
}

std::array<std::uint8_t, 3> StiffnessColour(const Settings& s, double k) {
  const double span = s.k_max - s.k_min;
  const double t = span > 0 ? std::clamp((k - s.k_min) / span, 0.0, 1.0) : 0.5;
  // hue 120 deg (green) -> 0 deg (red) at full saturation, lightness 0.5
  const double r = std::min(1.0, 2.0 * t);
  const double g = std::min(1.0, 2.0 * (1.0 - t));
  return {static_cast<std::uint8_t>(std::lround(255 * r)), static_cast<std::uint8_t>(std::lround(255 * g)), 0};
}

Packed PackTransform(const Settings& s, const std::string& device, TimeNs stamp, const Eigen::Vector3d& position_m,
                     const Eigen::Quaterniond& rotation) {
  Eigen::Isometry3d robot = Eigen::Isometry3d::Identity();
  robot.linear() = rotation.normalized().toRotationMatrix();
  robot.translation() = position_m * 1000.0;
  igtl::Matrix4x4 m;
  ToMatrix(s.robot_to_ras * robot, m);
  auto msg = igtl::TransformMessage::New();
  Stamp(msg, device, stamp);
  msg->SetMatrix(m);
  return Finish(msg);
}

Packed PackImage(const Settings& s, const std::string& device, const Outgoing& o) {
  const int components = o.encoding == Encoding::kRgb8 ? 3 : 1;
  const std::size_t pixel = o.encoding == Encoding::kMono16 ? 2 : static_cast<std::size_t>(components);
  const std::size_t row = static_cast<std::size_t>(o.width) * pixel;
  if (!o.pixels || o.width == 0 || o.height == 0 || o.stride < row ||
      o.pixels->size() < static_cast<std::size_t>(o.stride) * (o.height - 1) + row) {
    return nullptr;
  }
  auto msg = igtl::ImageMessage::New();
  Stamp(msg, device, o.stamp);
  msg->SetDimensions(static_cast<int>(o.width), static_cast<int>(o.height), 1);
  msg->SetSpacing(static_cast<float>(s.image_spacing_mm[0]), static_cast<float>(s.image_spacing_mm[1]),
                  static_cast<float>(s.image_spacing_mm[2]));
  msg->SetNumComponents(components);
  msg->SetScalarType(o.encoding == Encoding::kMono16 ? igtl::ImageMessage::TYPE_UINT16
                                                     : igtl::ImageMessage::TYPE_UINT8);
  msg->SetEndian(igtl::ImageMessage::ENDIAN_LITTLE);  // mono16 as it lies in memory (x86, arm64)
  msg->SetCoordinateSystem(igtl::ImageMessage::COORDINATE_RAS);
  igtl::Matrix4x4 m;  // the image in the RAS x-y plane, origin at 0: placing it is Slicer's business
  igtl::IdentityMatrix(m);
  msg->SetMatrix(m);
  msg->AllocateScalars();
  auto* dst = static_cast<std::uint8_t*>(msg->GetScalarPointer());
  for (std::uint32_t y = 0; y < o.height; ++y) {
    std::memcpy(dst + y * row, o.pixels->data() + static_cast<std::size_t>(y) * o.stride, row);
  }
  return Finish(msg);
}

Packed PackCloud(const Settings& s, const std::string& device, TimeNs stamp, const msg::PointCloudData& cloud) {
  auto msg = igtl::PolyDataMessage::New();
  Stamp(msg, device, stamp);
  auto points = igtl::PolyDataPointArray::New();
  auto vertices = igtl::PolyDataCellArray::New();
  const std::size_t n = cloud.size();
  points->SetNumberOfPoints(static_cast<int>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = ToRasMm(s, cloud.xyz[i].cast<double>());
    points->SetPoint(static_cast<unsigned int>(i), static_cast<float>(p.x()), static_cast<float>(p.y()),
                     static_cast<float>(p.z()));
    igtlUint32 id = static_cast<igtlUint32>(i);
    vertices->AddCell(1, &id);
  }
  msg->SetPoints(points);
  msg->SetVertices(vertices);
  if (cloud.rgb.size() == n && n > 0) {
    auto rgba = igtl::PolyDataAttribute::New();
    rgba->SetType(igtl::PolyDataAttribute::POINT_RGBA);
    rgba->SetName("rgba");
    rgba->SetSize(static_cast<igtlUint32>(n));
    std::vector<igtlFloat32> data(4 * n);
    for (std::size_t i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) data[4 * i + c] = static_cast<float>(cloud.rgb[i][c]) / 255.0f;
      data[4 * i + 3] = 1.0f;
    }
    rgba->SetData(data.data());
    msg->AddAttribute(rgba);
  }
  return Finish(msg);
}

namespace {
igtl::PointElement::Pointer Element(const std::string& name, const std::string& group, const Eigen::Vector3d& ras,
                                    std::array<std::uint8_t, 3> rgb, float radius_mm) {
  auto e = igtl::PointElement::New();
  e->SetName(name.c_str());
  e->SetGroupName(group.c_str());
  e->SetRGBA(rgb[0], rgb[1], rgb[2], 255);
  e->SetPosition(static_cast<float>(ras.x()), static_cast<float>(ras.y()), static_cast<float>(ras.z()));
  e->SetRadius(radius_mm);
  e->SetOwner("RSOI");
  return e;
}

std::string Fixed(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.5g", v);
  return buf;
}
}  // namespace

Packed PackCloudAsPoints(const Settings& s, const std::string& device, TimeNs stamp, const msg::PointCloudData& cloud) {
  auto msg = igtl::PointMessage::New();
  Stamp(msg, device, stamp);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::array<std::uint8_t, 3> rgb =
        cloud.rgb.size() == cloud.size() ? cloud.rgb[i] : std::array<std::uint8_t, 3>{200, 200, 200};
    auto e = Element(device + "-" + std::to_string(i), "Cloud", ToRasMm(s, cloud.xyz[i].cast<double>()), rgb, 1.0f);
    msg->AddPointElement(e);
  }
  return Finish(msg);
}

Packed PackContactPoint(const Settings& s, const std::string& device, TimeNs stamp, const Eigen::Vector3d& position_m,
                        double force_n, std::uint32_t index) {
  auto msg = igtl::PointMessage::New();
  Stamp(msg, device, stamp);
  auto e = Element("C" + std::to_string(index) + " " + Fixed(force_n) + " N", "Contact", ToRasMm(s, position_m),
                   {255, 255, 0}, 2.0f);
  msg->AddPointElement(e);
  return Finish(msg);
}

Packed PackPalpationPoints(const Settings& s, const std::string& device, TimeNs stamp,
                           const std::vector<Palpation>& palpations) {
  auto msg = igtl::PointMessage::New();
  Stamp(msg, device, stamp);
  for (const Palpation& p : palpations) {
    auto e = Element("P" + std::to_string(p.index) + " k=" + Fixed(p.stiffness) +
                         (s.stiffness_units.empty() ? "" : " " + s.stiffness_units),
                     "Palpation", ToRasMm(s, p.position_m), StiffnessColour(s, p.stiffness), 2.5f);
    msg->AddPointElement(e);
  }
  return Finish(msg);
}

Packed PackPalpationModel(const Settings& s, const std::string& device, TimeNs stamp,
                          const std::vector<Palpation>& palpations) {
  msg::PointCloudData cloud;
  for (const Palpation& p : palpations) {
    cloud.xyz.push_back(p.position_m.cast<float>());
    cloud.rgb.push_back(StiffnessColour(s, p.stiffness));
  }
  return PackCloud(s, device, stamp, cloud);
}

Packed PackString(const std::string& device, TimeNs stamp, const std::string& text) {
  auto msg = igtl::StringMessage::New();
  Stamp(msg, device, stamp);
  msg->SetEncoding(3);  // US-ASCII
  msg->SetString(text.c_str());
  return Finish(msg);
}

Packed PackStatus(const std::string& device, TimeNs stamp, bool ok, const std::string& text) {
  auto msg = igtl::StatusMessage::New();
  Stamp(msg, device, stamp);
  msg->SetCode(ok ? igtl::StatusMessage::STATUS_OK : igtl::StatusMessage::STATUS_UNKNOWN_ERROR);
  msg->SetSubCode(0);
  msg->SetErrorName(ok ? "" : "mode change");
  msg->SetStatusString(text.c_str());
  return Finish(msg);
}

namespace {
// The body into a message of the header's type; the CRC-64 checked by the library's Unpack(1).
template <class M>
Decoded Load(M* msg, igtl::MessageHeader* header, const std::vector<std::uint8_t>& body) {
  msg->SetMessageHeader(header);
  msg->AllocatePack();
  if (static_cast<std::size_t>(msg->GetPackBodySize()) != body.size()) return Decoded::kBadBody;
  std::memcpy(msg->GetPackBodyPointer(), body.data(), body.size());
  return (msg->Unpack(1) & igtl::MessageHeader::UNPACK_BODY) ? Decoded::kOk : Decoded::kBadCrc;
}
}  // namespace

Decoded UnpackTransform(const Settings& s, igtl::MessageHeader* header, const std::vector<std::uint8_t>& body,
                        Eigen::Vector3d& position_m, Eigen::Quaterniond& rotation) {
  if (body.size() != 48) return Decoded::kBadBody;  // 12 float32: the only TRANSFORM body there is
  auto msg = igtl::TransformMessage::New();
  const Decoded d = Load(msg.GetPointer(), header, body);
  if (d != Decoded::kOk) return d;
  igtl::Matrix4x4 m;
  msg->GetMatrix(m);
  Eigen::Isometry3d ras = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) ras.matrix()(r, c) = m[r][c];
  }
  if (!ras.matrix().allFinite()) return Decoded::kBadBody;
  const Eigen::Isometry3d robot = s.robot_to_ras.inverse() * ras;
  // A rigid transform only: Slicer may send scaled or sheared ones, which no robot pose holds.
  const Eigen::Matrix3d r = robot.linear();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 || r.determinant() < 0) {
    return Decoded::kBadBody;
  }
  rotation = Eigen::Quaterniond(r).normalized();
  position_m = robot.translation() / 1000.0;
  return Decoded::kOk;
}

Decoded UnpackString(igtl::MessageHeader* header, const std::vector<std::uint8_t>& body, std::string& text) {
  if (body.size() < sizeof(igtl_string_header)) return Decoded::kBadBody;
  igtl_string_header h;
  std::memcpy(&h, body.data(), sizeof h);
  igtl_string_convert_byte_order(&h);
  if (sizeof h + h.length != body.size()) return Decoded::kBadBody;  // the library would read past the body
  auto msg = igtl::StringMessage::New();
  const Decoded d = Load(msg.GetPointer(), header, body);
  if (d != Decoded::kOk) return d;
  text = msg->GetString();
  return Decoded::kOk;
}

}  // namespace rsoi::igtl_bridge
