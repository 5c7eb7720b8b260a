// Converters between the SDK messages and the idlc-generated structs. Writing borrows the SDK
// value's buffers (no copy before serialisation); reading copies into fresh SDK buffers.
#include "transport/dds/wire_types.hpp"

#include <algorithm>
#include <cstring>
#include <memory>
#include <string>

#include "rsoi/msg/all.hpp"

#include "CameraInfo.h"
#include "ContactEvent.h"
#include "Image.h"
#include "JointState.h"
#include "ModeAck.h"
#include "ModeCommand.h"
#include "OperatingState.h"
#include "PointCloud.h"
#include "Polygon2D.h"
#include "Pose.h"
#include "StateCommand.h"
#include "StereoImage.h"
#include "TissueEstimate.h"
#include "Transform.h"
#include "Twist.h"
#include "Vector3.h"
#include "Wrench.h"

namespace rsoi::framework::dds {

namespace {

static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "points are packed float triples");
static_assert(sizeof(Eigen::Vector2d) == 2 * sizeof(double), "polygon vertices are packed double pairs");
static_assert(sizeof(std::array<std::uint8_t, 3>) == 3, "colours are packed octet triples");

// --- writing: borrow -------------------------------------------------------------------------

char* Borrow(const std::string& s) { return const_cast<char*>(s.c_str()); }

template <class Seq, class Elem>
void Borrow(Seq& seq, const Elem* data, std::size_t n) {
  using Buffer = std::remove_pointer_t<decltype(seq._buffer)>;
  static_assert(sizeof(Buffer) == 1 || sizeof(Elem) % sizeof(Buffer) == 0);
  const std::size_t count = n * sizeof(Elem) / sizeof(Buffer);
  seq._maximum = seq._length = static_cast<std::uint32_t>(count);
  seq._buffer = count == 0 ? nullptr : const_cast<Buffer*>(reinterpret_cast<const Buffer*>(data));
  seq._release = false;
}

void BorrowStrings(dds_sequence_string& seq, const std::vector<std::string>& v, std::vector<char*>& scratch) {
  scratch.resize(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) scratch[i] = Borrow(v[i]);
  Borrow(seq, scratch.data(), scratch.size());
}

void ToWire(const msg::Header& h, rsoi_dds_Header& w) {
  w.stamp_ns = h.stamp_ns;
  w.frame_id = Borrow(h.frame_id);
  w.seq = h.seq;
}

template <class V>
void Put(const V& v, double* out) {
  std::copy_n(v.data(), v.size(), out);
}

void Put(const Eigen::Quaterniond& q, double* out) { std::copy_n(q.coeffs().data(), 4, out); }  // x y z w

void ToWire(const msg::Image& m, rsoi_dds_Image& w) {
  ToWire(m.header, w.header);
  w.width = m.width;
  w.height = m.height;
  w.stride = m.stride;
  w.encoding = Borrow(m.encoding);
  if (m.data) {
    Borrow(w.data, m.data->data(), m.data->size());
  } else {
    Borrow(w.data, static_cast<const std::uint8_t*>(nullptr), 0);
  }
}

// --- reading: copy ---------------------------------------------------------------------------

std::string Str(const char* s) { return s ? std::string(s) : std::string(); }

template <class Elem, class Seq>
std::vector<Elem> Copy(const Seq& seq) {
  using Buffer = std::remove_pointer_t<decltype(seq._buffer)>;
  const std::size_t n = seq._length * sizeof(Buffer) / sizeof(Elem);
  std::vector<Elem> v(n);
  if (n > 0) std::memcpy(static_cast<void*>(v.data()), seq._buffer, n * sizeof(Elem));
  return v;
}

std::vector<std::string> CopyStrings(const dds_sequence_string& seq) {
  std::vector<std::string> v;
  v.reserve(seq._length);
  for (std::uint32_t i = 0; i < seq._length; ++i) v.push_back(Str(seq._buffer[i]));
  return v;
}

msg::Header FromWire(const rsoi_dds_Header& w) { return {w.stamp_ns, Str(w.frame_id), w.seq}; }

Eigen::Vector3d Vec3(const double* p) { return {p[0], p[1], p[2]}; }
Eigen::Quaterniond Quat(const double* p) { return Eigen::Quaterniond(p[3], p[0], p[1], p[2]); }  // w x y z

msg::Image FromWire(const rsoi_dds_Image& w) {
  msg::Image m;
  m.header = FromWire(w.header);
  m.width = w.width;
  m.height = w.height;
  m.stride = w.stride;
  m.encoding = Str(w.encoding);
  m.data = std::make_shared<const std::vector<std::uint8_t>>(Copy<std::uint8_t>(w.data));
  return m;
}

// --- per type ----------------------------------------------------------------------------------

template <class Sdk, class Wire>
struct Conv;

template <>
struct Conv<msg::Vector3, rsoi_dds_Vector3> {
  static void To(const msg::Vector3& m, rsoi_dds_Vector3& w, WriteScratch&) {
    ToWire(m.header, w.header);
    Put(m.value, w.value);
  }
  static void From(const rsoi_dds_Vector3& w, msg::Vector3& m) {
    m.header = FromWire(w.header);
    m.value = Vec3(w.value);
  }
};

template <>
struct Conv<msg::Pose, rsoi_dds_Pose> {
  static void To(const msg::Pose& m, rsoi_dds_Pose& w, WriteScratch&) {
    ToWire(m.header, w.header);
    Put(m.position, w.position);
    Put(m.orientation, w.orientation);
  }
  static void From(const rsoi_dds_Pose& w, msg::Pose& m) {
    m.header = FromWire(w.header);
    m.position = Vec3(w.position);
    m.orientation = Quat(w.orientation);
  }
};

template <>
struct Conv<msg::Twist, rsoi_dds_Twist> {
  static void To(const msg::Twist& m, rsoi_dds_Twist& w, WriteScratch&) {
    ToWire(m.header, w.header);
    Put(m.linear, w.linear);
    Put(m.angular, w.angular);
  }
  static void From(const rsoi_dds_Twist& w, msg::Twist& m) {
    m.header = FromWire(w.header);
    m.linear = Vec3(w.linear);
    m.angular = Vec3(w.angular);
  }
};

template <>
struct Conv<msg::Wrench, rsoi_dds_Wrench> {
  static void To(const msg::Wrench& m, rsoi_dds_Wrench& w, WriteScratch&) {
    ToWire(m.header, w.header);
    Put(m.force, w.force);
    Put(m.torque, w.torque);
  }
  static void From(const rsoi_dds_Wrench& w, msg::Wrench& m) {
    m.header = FromWire(w.header);
    m.force = Vec3(w.force);
    m.torque = Vec3(w.torque);
  }
};

template <>
struct Conv<msg::Transform, rsoi_dds_Transform> {
  static void To(const msg::Transform& m, rsoi_dds_Transform& w, WriteScratch&) {
    ToWire(m.header, w.header);
    w.child_frame_id = Borrow(m.child_frame_id);
    Put(m.translation, w.translation);
    Put(m.rotation, w.rotation);
  }
  static void From(const rsoi_dds_Transform& w, msg::Transform& m) {
    m.header = FromWire(w.header);
    m.child_frame_id = Str(w.child_frame_id);
    m.translation = Vec3(w.translation);
    m.rotation = Quat(w.rotation);
  }
};

template <>
struct Conv<msg::JointState, rsoi_dds_JointState> {
  static void To(const msg::JointState& m, rsoi_dds_JointState& w, WriteScratch& s) {
    ToWire(m.header, w.header);
    BorrowStrings(w.name, m.name, s.strings[0]);
    Borrow(w.position, m.position.data(), m.position.size());
    Borrow(w.velocity, m.velocity.data(), m.velocity.size());
    Borrow(w.effort, m.effort.data(), m.effort.size());
  }
  static void From(const rsoi_dds_JointState& w, msg::JointState& m) {
    m.header = FromWire(w.header);
    m.name = CopyStrings(w.name);
    m.position = Copy<double>(w.position);
    m.velocity = Copy<double>(w.velocity);
    m.effort = Copy<double>(w.effort);
  }
};

template <>
struct Conv<msg::OperatingState, rsoi_dds_OperatingState> {
  static void To(const msg::OperatingState& m, rsoi_dds_OperatingState& w, WriteScratch&) {
    ToWire(m.header, w.header);
    w.state = static_cast<std::uint8_t>(m.state);
    w.is_homed = m.is_homed;
    w.is_busy = m.is_busy;
  }
  static void From(const rsoi_dds_OperatingState& w, msg::OperatingState& m) {
    m.header = FromWire(w.header);
    // An unknown state from a newer peer reads as FAULT, the state that commands nothing.
    m.state = w.state <= static_cast<std::uint8_t>(msg::OperatingState::State::kFault)
                  ? static_cast<msg::OperatingState::State>(w.state)
                  : msg::OperatingState::State::kFault;
    m.is_homed = w.is_homed;
    m.is_busy = w.is_busy;
  }
};

template <>
struct Conv<msg::StateCommand, rsoi_dds_StateCommand> {
  static void To(const msg::StateCommand& m, rsoi_dds_StateCommand& w, WriteScratch&) {
    ToWire(m.header, w.header);
    w.command = static_cast<std::uint8_t>(m.command);
  }
  static void From(const rsoi_dds_StateCommand& w, msg::StateCommand& m) {
    m.header = FromWire(w.header);
    // An unknown command reads as disable, the one that stops motion.
    m.command = w.command <= static_cast<std::uint8_t>(msg::StateCommand::Command::kResume)
                    ? static_cast<msg::StateCommand::Command>(w.command)
                    : msg::StateCommand::Command::kDisable;
  }
};

template <>
struct Conv<msg::ContactEvent, rsoi_dds_ContactEvent> {
  static void To(const msg::ContactEvent& m, rsoi_dds_ContactEvent& w, WriteScratch&) {
    ToWire(m.header, w.header);
    w.in_contact = m.in_contact;
    Put(m.location, w.location);
    w.normal_force = m.normal_force;
  }
  static void From(const rsoi_dds_ContactEvent& w, msg::ContactEvent& m) {
    m.header = FromWire(w.header);
    m.in_contact = w.in_contact;
    m.location = Vec3(w.location);
    m.normal_force = w.normal_force;
  }
};

template <>
struct Conv<msg::TissueEstimate, rsoi_dds_TissueEstimate> {
  static void To(const msg::TissueEstimate& m, rsoi_dds_TissueEstimate& w, WriteScratch& s) {
    ToWire(m.header, w.header);
    w.model = Borrow(m.model);
    BorrowStrings(w.parameter_names, m.parameter_names, s.strings[0]);
    Borrow(w.parameters, m.parameters.data(), m.parameters.size());
    w.stiffness = m.stiffness;
    w.stiffness_index = m.stiffness_index;
    w.converged = m.converged;
    w.residual = m.residual;
    w.in_contact = m.in_contact;
    Put(m.contact_location, w.contact_location);
  }
  static void From(const rsoi_dds_TissueEstimate& w, msg::TissueEstimate& m) {
    m.header = FromWire(w.header);
    m.model = Str(w.model);
    m.parameter_names = CopyStrings(w.parameter_names);
    m.parameters = Copy<double>(w.parameters);
    m.stiffness = w.stiffness;
    m.stiffness_index = w.stiffness_index;
    m.converged = w.converged;
    m.residual = w.residual;
    m.in_contact = w.in_contact;
    m.contact_location = Vec3(w.contact_location);
  }
};

template <>
struct Conv<msg::Image, rsoi_dds_Image> {
  static void To(const msg::Image& m, rsoi_dds_Image& w, WriteScratch&) { ToWire(m, w); }
  static void From(const rsoi_dds_Image& w, msg::Image& m) { m = FromWire(w); }
};

template <>
struct Conv<msg::StereoImage, rsoi_dds_StereoImage> {
  static void To(const msg::StereoImage& m, rsoi_dds_StereoImage& w, WriteScratch&) {
    ToWire(m.header, w.header);
    ToWire(m.left, w.left);
    ToWire(m.right, w.right);
  }
  static void From(const rsoi_dds_StereoImage& w, msg::StereoImage& m) {
    m.header = FromWire(w.header);
    m.left = FromWire(w.left);
    m.right = FromWire(w.right);
  }
};

template <>
struct Conv<msg::CameraInfo, rsoi_dds_CameraInfo> {
  static void To(const msg::CameraInfo& m, rsoi_dds_CameraInfo& w, WriteScratch&) {
    ToWire(m.header, w.header);
    w.width = m.width;
    w.height = m.height;
    w.distortion_model = Borrow(m.distortion_model);
    Borrow(w.d, m.d.data(), m.d.size());
    std::copy(m.k.begin(), m.k.end(), w.k);
    std::copy(m.r.begin(), m.r.end(), w.r);
    std::copy(m.p.begin(), m.p.end(), w.p);
    w.baseline_m = m.baseline_m;
  }
  static void From(const rsoi_dds_CameraInfo& w, msg::CameraInfo& m) {
    m.header = FromWire(w.header);
    m.width = w.width;
    m.height = w.height;
    m.distortion_model = Str(w.distortion_model);
    m.d = Copy<double>(w.d);
    std::copy_n(w.k, 9, m.k.begin());
    std::copy_n(w.r, 9, m.r.begin());
    std::copy_n(w.p, 12, m.p.begin());
    m.baseline_m = w.baseline_m;
  }
};

template <>
struct Conv<msg::PointCloud, rsoi_dds_PointCloud> {
  static void To(const msg::PointCloud& m, rsoi_dds_PointCloud& w, WriteScratch&) {
    ToWire(m.header, w.header);
    static const msg::PointCloudData kEmpty;
    const msg::PointCloudData& d = m.data ? *m.data : kEmpty;
    Borrow(w.xyz, d.xyz.data(), d.xyz.size());
    Borrow(w.normals, d.normals.data(), d.normals.size());
    Borrow(w.rgb, d.rgb.data(), d.rgb.size());
    Borrow(w.row, d.row.data(), d.row.size());
    Borrow(w.col, d.col.data(), d.col.size());
  }
  static void From(const rsoi_dds_PointCloud& w, msg::PointCloud& m) {
    m.header = FromWire(w.header);
    auto d = std::make_shared<msg::PointCloudData>();
    d->xyz = Copy<Eigen::Vector3f>(w.xyz);
    d->normals = Copy<Eigen::Vector3f>(w.normals);
    d->rgb = Copy<std::array<std::uint8_t, 3>>(w.rgb);
    d->row = Copy<std::int32_t>(w.row);
    d->col = Copy<std::int32_t>(w.col);
    m.data = std::move(d);
  }
};

template <>
struct Conv<msg::Polygon2D, rsoi_dds_Polygon2D> {
  static void To(const msg::Polygon2D& m, rsoi_dds_Polygon2D& w, WriteScratch&) {
    ToWire(m.header, w.header);
    Borrow(w.points, m.points.data(), m.points.size());
  }
  static void From(const rsoi_dds_Polygon2D& w, msg::Polygon2D& m) {
    m.header = FromWire(w.header);
    m.points = Copy<Eigen::Vector2d>(w.points);
  }
};

template <>
struct Conv<msg::ModeCommand, rsoi_dds_ModeCommand> {
  static void To(const msg::ModeCommand& m, rsoi_dds_ModeCommand& w, WriteScratch&) {
    ToWire(m.header, w.header);
    w.mode = Borrow(m.mode);
    w.request_id = m.request_id;
  }
  static void From(const rsoi_dds_ModeCommand& w, msg::ModeCommand& m) {
    m.header = FromWire(w.header);
    m.mode = Str(w.mode);
    m.request_id = w.request_id;
  }
};

template <>
struct Conv<msg::ModeAck, rsoi_dds_ModeAck> {
  static void To(const msg::ModeAck& m, rsoi_dds_ModeAck& w, WriteScratch& s) {
    ToWire(m.header, w.header);
    w.request_id = m.request_id;
    w.mode = Borrow(m.mode);
    w.previous_mode = Borrow(m.previous_mode);
    w.success = m.success;
    w.message = Borrow(m.message);
    BorrowStrings(w.activated, m.activated, s.strings[0]);
    BorrowStrings(w.deactivated, m.deactivated, s.strings[1]);
  }
  static void From(const rsoi_dds_ModeAck& w, msg::ModeAck& m) {
    m.header = FromWire(w.header);
    m.request_id = w.request_id;
    m.mode = Str(w.mode);
    m.previous_mode = Str(w.previous_mode);
    m.success = w.success;
    m.message = Str(w.message);
    m.activated = CopyStrings(w.activated);
    m.deactivated = CopyStrings(w.deactivated);
  }
};

template <class Sdk, class Wire>
WireType Make(const dds_topic_descriptor_t& descriptor) {
  WireType t;
  t.name = Sdk::kTypeName;
  t.version = Sdk::kTypeVersion;
  t.descriptor = &descriptor;
  t.ops = &TypeOpsOf<Sdk>();
  t.to_wire = [](const void* sdk, void* wire, WriteScratch& scratch) {
    Conv<Sdk, Wire>::To(*static_cast<const Sdk*>(sdk), *static_cast<Wire*>(wire), scratch);
  };
  t.from_wire = [](const void* wire, void* sdk) {
    Sdk value;
    Conv<Sdk, Wire>::From(*static_cast<const Wire*>(wire), value);
    *static_cast<Sdk*>(sdk) = std::move(value);
  };
  return t;
}

}  // namespace

const std::vector<WireType>& WireTypes() {
  static const std::vector<WireType> types = {
      Make<msg::Vector3, rsoi_dds_Vector3>(rsoi_dds_Vector3_desc),
      Make<msg::Pose, rsoi_dds_Pose>(rsoi_dds_Pose_desc),
      Make<msg::Twist, rsoi_dds_Twist>(rsoi_dds_Twist_desc),
      Make<msg::Wrench, rsoi_dds_Wrench>(rsoi_dds_Wrench_desc),
      Make<msg::Transform, rsoi_dds_Transform>(rsoi_dds_Transform_desc),
      Make<msg::JointState, rsoi_dds_JointState>(rsoi_dds_JointState_desc),
      Make<msg::OperatingState, rsoi_dds_OperatingState>(rsoi_dds_OperatingState_desc),
      Make<msg::StateCommand, rsoi_dds_StateCommand>(rsoi_dds_StateCommand_desc),
      Make<msg::ContactEvent, rsoi_dds_ContactEvent>(rsoi_dds_ContactEvent_desc),
      Make<msg::TissueEstimate, rsoi_dds_TissueEstimate>(rsoi_dds_TissueEstimate_desc),
      Make<msg::Image, rsoi_dds_Image>(rsoi_dds_Image_desc),
      Make<msg::StereoImage, rsoi_dds_StereoImage>(rsoi_dds_StereoImage_desc),
      Make<msg::CameraInfo, rsoi_dds_CameraInfo>(rsoi_dds_CameraInfo_desc),
      Make<msg::PointCloud, rsoi_dds_PointCloud>(rsoi_dds_PointCloud_desc),
      Make<msg::Polygon2D, rsoi_dds_Polygon2D>(rsoi_dds_Polygon2D_desc),
      Make<msg::ModeCommand, rsoi_dds_ModeCommand>(rsoi_dds_ModeCommand_desc),
      Make<msg::ModeAck, rsoi_dds_ModeAck>(rsoi_dds_ModeAck_desc),
  };
  return types;
}

const WireType* FindWireType(std::string_view name, int version) {
  for (const auto& t : WireTypes()) {
    if (t.name == name && t.version == version) return &t;
  }
  return nullptr;
}

}  // namespace rsoi::framework::dds
