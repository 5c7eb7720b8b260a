// test_nan_effort: a robot driver that, once its command goes stale, reports NaN as the effort of
// its second joint (a torque estimate divided by a zero velocity).
#include <limits>

#include <rsoi/rsoi.hpp>

namespace {
class NanEffort final : public rsoi::Component {
 public:
  NanEffort() : in_(DeclareInput<rsoi::msg::Vector3>("in")), out_(DeclareOutput<rsoi::msg::JointState>("measured_js")) {
    msg_.name = {"j1", "j2", "j3"};
    msg_.position = {0.0, 0.0, 0.0};
    msg_.velocity = {0.0, 0.0, 0.0};
    msg_.effort = {0.0, 0.0, 0.0};
  }

 protected:
  rsoi::StepResult OnStep() override {
    const bool stale = in_.Read() == rsoi::ReadStatus::kStale;
    msg_.effort[1] = stale ? std::numeric_limits<double>::quiet_NaN() : 0.0;
    out_.Write(msg_);
    return rsoi::StepResult::kOk;
  }

 private:
  rsoi::InputPort<rsoi::msg::Vector3>& in_;
  rsoi::OutputPort<rsoi::msg::JointState>& out_;
  rsoi::msg::JointState msg_;
};
}  // namespace

RSOI_PLUGIN(NanEffort, "test_nan_effort", "1.0.0")
