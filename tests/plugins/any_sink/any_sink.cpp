// test_any_sink: drains an any-type input and an optional Wrench input.
#include <rsoi/rsoi.hpp>

namespace {
class AnySink final : public rsoi::Component {
 public:
  AnySink()
      : in_(DeclareAnyInput("in")), aux_(DeclareInput<rsoi::msg::Wrench>("aux", {.units = "N", .required = false})) {}

 protected:
  rsoi::StepResult OnStep() override {
    while (in_.Read() == rsoi::ReadStatus::kNew) ++count_;
    (void)aux_.Read();
    return rsoi::StepResult::kOk;
  }

 private:
  rsoi::AnyInputPort& in_;
  rsoi::InputPort<rsoi::msg::Wrench>& aux_;
  std::uint64_t count_ = 0;
};
}  // namespace

RSOI_PLUGIN(AnySink, "test_any_sink", "1.0.0")
