// test_nan_point: a reconstruction that, once its input goes stale, publishes a cloud with one
// point at NaN (an invalid disparity left in) — inside the shared payload, not in a scalar field.
#include <limits>
#include <memory>

#include <rsoi/rsoi.hpp>

namespace {
std::shared_ptr<const rsoi::msg::PointCloudData> Grid(bool with_nan) {
  auto d = std::make_shared<rsoi::msg::PointCloudData>();
  for (int i = 0; i < 100; ++i)
    d->xyz.emplace_back(0.001f * static_cast<float>(i % 10), 0.001f * static_cast<float>(i / 10), 0.1f);
  if (with_nan) d->xyz[42].z() = std::numeric_limits<float>::quiet_NaN();
  return d;
}

class NanPoint final : public rsoi::Component {
 public:
  NanPoint() : in_(DeclareInput<rsoi::msg::Vector3>("in")), out_(DeclareOutput<rsoi::msg::PointCloud>("cloud")) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config&) override {
    good_ = Grid(false);
    bad_ = Grid(true);
    return rsoi::CallbackReturn::kSuccess;
  }
  rsoi::StepResult OnStep() override {
    msg_.data = in_.Read() == rsoi::ReadStatus::kStale ? bad_ : good_;
    msg_.header.frame_id = "camera";
    out_.Write(msg_);
    return rsoi::StepResult::kOk;
  }

 private:
  rsoi::InputPort<rsoi::msg::Vector3>& in_;
  rsoi::OutputPort<rsoi::msg::PointCloud>& out_;
  rsoi::msg::PointCloud msg_;
  std::shared_ptr<const rsoi::msg::PointCloudData> good_;
  std::shared_ptr<const rsoi::msg::PointCloudData> bad_;
};
}  // namespace

RSOI_PLUGIN(NanPoint, "test_nan_point", "1.0.0")
