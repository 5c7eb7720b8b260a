// tissue_phantom: the force a Hunt-Crossley tissue phantom applies to the slave tool tip, and
// ground-truth contact. See README.md for ports, config and behaviour on bad input.
#include <algorithm>
#include <optional>

#include <rsoi/phantom/phantom.hpp>
#include <rsoi/rsoi.hpp>

namespace {

using rsoi::phantom::Phantom;

class TissuePhantom final : public rsoi::Component {
 public:
  TissuePhantom()
      : tool_pose_(DeclareInput<rsoi::msg::Pose>("tool_pose",
                                                 {.units = "m", .doc = "Slave tool-tip pose in the robot frame."})),
        tool_twist_(DeclareInput<rsoi::msg::Twist>(
            "tool_twist", {.units = "m/s", .doc = "Slave tool-tip velocity in the robot frame.", .required = false})),
        wrench_(
            DeclareOutput<rsoi::msg::Wrench>("wrench", {.units = "N", .doc = "Force the tissue applies to the tool."})),
        contact_(DeclareOutput<rsoi::msg::ContactEvent>("contact", {.units = "m", .doc = "Ground-truth contact."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    const std::string name = config.Get<std::string>("phantom");
    try {
      phantom_.emplace(Phantom::Load(FindDataFile(name)));
    } catch (const std::runtime_error& e) {
      config.Fail("phantom", std::string("cannot load the phantom: ") + e.what());
    }
    origin_ = config.Get<Eigen::Vector3d>("origin_m");
    sample_depth_ = config.Get<double>("sample_depth_m", phantom_->lump_depth());
    const std::string frame = config.Get<std::string>("frame_id");
    wrench_msg_.header.frame_id = contact_msg_.header.frame_id = frame;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    in_contact_ = false;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    const bool pose_fresh = rsoi::IsFresh(tool_pose_.Read());
    const rsoi::ReadStatus twist_status = tool_twist_.Read();
    // An unconnected twist means no damping term; a connected but stale one is bad input.
    const bool twist_ok = !tool_twist_.connected() || rsoi::IsFresh(twist_status);
    Eigen::Vector3d force = Eigen::Vector3d::Zero();
    if (pose_fresh && twist_ok && tool_pose_.value().position.allFinite()) {
      const Eigen::Vector3d v = tool_twist_.connected() ? tool_twist_.value().linear : Eigen::Vector3d::Zero();
      force = Force(tool_pose_.value().position, v.allFinite() ? v : Eigen::Vector3d::Zero());
    }
    const bool touching = force.squaredNorm() > 0.0;
    if (touching && !in_contact_) contact_msg_.location = tool_pose_.value().position;
    in_contact_ = touching;
    Publish(force);
    return rsoi::StepResult::kOk;
  }

  void OnSafeState() override {
    in_contact_ = false;
    Publish(Eigen::Vector3d::Zero());
  }

 private:
  // Hunt-Crossley along the outward normal; indentation is the depth below the surface measured
  // along the normal (to first order: vertical depth times n_z).
  Eigen::Vector3d Force(const Eigen::Vector3d& tip, const Eigen::Vector3d& velocity) const {
    const Eigen::Vector3d p = tip - origin_;
    if (!phantom_->InFootprint(p.x(), p.y())) return Eigen::Vector3d::Zero();
    const double surface = phantom_->Height(p.x(), p.y());
    if (surface <= 0.0 || p.z() >= surface) return Eigen::Vector3d::Zero();
    const Eigen::Vector3d n = phantom_->Normal(p.x(), p.y());
    const double indentation = (surface - p.z()) * n.z();
    const double rate = -velocity.dot(n);
    const double f = phantom_->TissueAt(p.x(), p.y(), sample_depth_).Force(indentation, rate);
    return f * n;
  }

  void Publish(const Eigen::Vector3d& force) {
    const rsoi::TimeNs now = Now();
    ++seq_;
    wrench_msg_.header.stamp_ns = contact_msg_.header.stamp_ns = now;
    wrench_msg_.header.seq = contact_msg_.header.seq = seq_;
    wrench_msg_.force = force;
    contact_msg_.in_contact = in_contact_;
    contact_msg_.normal_force = force.norm();
    wrench_.Write(wrench_msg_);
    contact_.Write(contact_msg_);
  }

  rsoi::InputPort<rsoi::msg::Pose>& tool_pose_;
  rsoi::InputPort<rsoi::msg::Twist>& tool_twist_;
  rsoi::OutputPort<rsoi::msg::Wrench>& wrench_;
  rsoi::OutputPort<rsoi::msg::ContactEvent>& contact_;
  std::optional<Phantom> phantom_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double sample_depth_ = 0.0;
  bool in_contact_ = false;
  std::uint64_t seq_ = 0;
  rsoi::msg::Wrench wrench_msg_;
  rsoi::msg::ContactEvent contact_msg_;
};

}  // namespace

RSOI_PLUGIN(TissuePhantom, "tissue_phantom", "1.0.0")
