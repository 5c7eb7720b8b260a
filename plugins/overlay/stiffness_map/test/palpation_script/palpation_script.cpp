// test_palpation_script: a test-only source of TissueEstimates (scripted palpations) and fixed
// transforms, standing in for an estimator and for registration in the overlay's tests.
#include <algorithm>
#include <vector>

#include <rsoi/rsoi.hpp>

namespace {

struct Step {
  Eigen::Vector3d at;
  double k;
  double from_s;
  double to_s;
  double converged_after_s;
  Eigen::Vector3d moved_to;  // location from half-way through (an estimator reporting where it measured)
};

class PalpationScript final : public rsoi::Component {
 public:
  PalpationScript()
      : estimate_(DeclareOutput<rsoi::msg::TissueEstimate>("estimate", {.units = "N/m^n, m"})),
        camera_(DeclareOutput<rsoi::msg::Transform>("camera_to_robot", {.units = "m"})),
        local_(DeclareOutput<rsoi::msg::Transform>("local_to_robot", {.units = "m"})),
        tool_(DeclareOutput<rsoi::msg::Pose>("tool_pose", {.units = "m"})),
        contact_(DeclareOutput<rsoi::msg::ContactEvent>("contact", {.units = "m"})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    steps_.clear();
    for (const rsoi::Config& s : config.Get<std::vector<rsoi::Config>>("palpations")) {
      steps_.push_back({s.Get<Eigen::Vector3d>("at"), s.Get<double>("k"), s.Get<double>("from_s"),
                        s.Get<double>("to_s"), s.Get<double>("converged_after_s", 0.0),
                        s.Get<Eigen::Vector3d>("moved_to", s.Get<Eigen::Vector3d>("at"))});
    }
    cam_.header.frame_id = "robot";
    cam_.child_frame_id = "camera_left";
    cam_.translation = config.Get<Eigen::Vector3d>("camera_translation");
    const std::vector<double> q = config.Get<std::vector<double>>("camera_rotation_xyzw");
    cam_.rotation = Eigen::Quaterniond(q.at(3), q.at(0), q.at(1), q.at(2)).normalized();
    loc_.header.frame_id = "robot";
    loc_.child_frame_id = "local";
    loc_.translation = config.Get<Eigen::Vector3d>("local_translation", Eigen::Vector3d::Zero());
    waypoints_.clear();
    for (const double v : config.Get<std::vector<double>>("waypoints", {})) waypoints_.push_back(v);
    hold_s_ = config.Get<double>("hold_s", 0.2);
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    const double t = rsoi::ToSeconds(Now());
    rsoi::msg::TissueEstimate e;
    e.header.stamp_ns = Now();
    e.model = "scripted";
    for (const Step& s : steps_) {
      if (t >= s.from_s && t < s.to_s) {
        e.in_contact = true;
        e.contact_location = t < 0.5 * (s.from_s + s.to_s) ? s.at : s.moved_to;
        // The estimate climbs to k over the first 0.1 s, as an estimator settles.
        e.stiffness = s.k * std::min(1.0, (t - s.from_s + 0.001) / 0.1);
        e.stiffness_index = e.stiffness;
        e.converged = t - s.from_s >= s.converged_after_s;
      }
    }
    estimate_.Write(e);
    rsoi::msg::ContactEvent c;
    c.header.stamp_ns = Now();
    c.in_contact = e.in_contact;
    c.location = e.contact_location;
    contact_.Write(c);
    if (waypoints_.size() >= 3) {
      // Holds each waypoint (x, y, z triples) for hold_s, then the last.
      const std::size_t n = waypoints_.size() / 3;
      const std::size_t i = std::min(n - 1, static_cast<std::size_t>(t / hold_s_));
      rsoi::msg::Pose pose;
      pose.header.stamp_ns = Now();
      pose.position = {waypoints_[3 * i], waypoints_[3 * i + 1], waypoints_[3 * i + 2]};
      tool_.Write(pose);
    }
    cam_.header.stamp_ns = Now();
    camera_.Write(cam_);
    loc_.header.stamp_ns = Now();
    local_.Write(loc_);
    return rsoi::StepResult::kOk;
  }

 private:
  rsoi::OutputPort<rsoi::msg::TissueEstimate>& estimate_;
  rsoi::OutputPort<rsoi::msg::Transform>& camera_;
  rsoi::OutputPort<rsoi::msg::Transform>& local_;
  rsoi::OutputPort<rsoi::msg::Pose>& tool_;
  rsoi::OutputPort<rsoi::msg::ContactEvent>& contact_;
  std::vector<Step> steps_;
  std::vector<double> waypoints_;
  double hold_s_ = 0.2;
  rsoi::msg::Transform cam_;
  rsoi::msg::Transform loc_;
};

}  // namespace

RSOI_PLUGIN(PalpationScript, "test_palpation_script", "1.0.0")
