// test_nan_parameter: an estimator that, once its input goes stale, reports a NaN as its third
// parameter while every scalar field stays finite — a NaN only a field-wise check can see.
#include <limits>

#include <rsoi/rsoi.hpp>

namespace {
class NanParameter final : public rsoi::Component {
 public:
  NanParameter()
      : in_(DeclareInput<rsoi::msg::Vector3>("in")), out_(DeclareOutput<rsoi::msg::TissueEstimate>("estimate")) {
    msg_.model = "hunt_crossley";
    msg_.parameter_names = {"k", "b", "n", "a0"};
    msg_.parameters = {500.0, 2.0, 1.4, 0.0};
  }

 protected:
  rsoi::StepResult OnStep() override {
    const rsoi::ReadStatus s = in_.Read();
    msg_.stiffness = 500.0;
    msg_.parameters[2] = s == rsoi::ReadStatus::kStale ? std::numeric_limits<double>::quiet_NaN() : 1.4;
    out_.Write(msg_);
    return rsoi::StepResult::kOk;
  }

 private:
  rsoi::InputPort<rsoi::msg::Vector3>& in_;
  rsoi::OutputPort<rsoi::msg::TissueEstimate>& out_;
  rsoi::msg::TissueEstimate msg_;
};
}  // namespace

RSOI_PLUGIN(NanParameter, "test_nan_parameter", "1.0.0")
