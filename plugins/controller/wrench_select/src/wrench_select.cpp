// wrench_select: forwards the single force command written this tick among up to four inputs,
// so that controllers that run in different modes can drive one device input. See README.md.
#include <array>
#include <cstdio>

#include <rsoi/rsoi.hpp>

namespace {

class WrenchSelect final : public rsoi::Component {
 public:
  WrenchSelect()
      : in_{&DeclareInput<rsoi::msg::Wrench>("in0", {.units = "N", .doc = "A candidate command.", .required = false}),
            &DeclareInput<rsoi::msg::Wrench>("in1", {.units = "N", .doc = "A candidate command.", .required = false}),
            &DeclareInput<rsoi::msg::Wrench>("in2", {.units = "N", .doc = "A candidate command.", .required = false}),
            &DeclareInput<rsoi::msg::Wrench>("in3", {.units = "N", .doc = "A candidate command.", .required = false})},
        out_(DeclareOutput<rsoi::msg::Wrench>("out", {.units = "N", .doc = "The input that was new this tick."})) {}

 protected:
  rsoi::CallbackReturn OnActivate() override {
    conflicts_ = 0;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnDeactivate() override {
    if (conflicts_ > 0) {
      std::snprintf(line_, sizeof line_,
                    "%llu tick(s) with more than one new command (two controllers active at once?): nothing sent then",
                    static_cast<unsigned long long>(conflicts_));
      Log(rsoi::LogLevel::kWarn, line_);
    }
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    rsoi::InputPort<rsoi::msg::Wrench>* chosen = nullptr;
    int fresh = 0;
    for (auto* in : in_) {
      // New this tick (not merely not stale): a controller that left the mode has stopped writing.
      if (in->Read() == rsoi::ReadStatus::kNew && in->value().force.allFinite() && in->value().torque.allFinite()) {
        chosen = in;
        ++fresh;
      }
    }
    if (fresh > 1) ++conflicts_;
    if (fresh != 1) return rsoi::StepResult::kOk;  // the device sees its command go stale and holds
    msg_ = chosen->value();
    msg_.header.stamp_ns = Now();
    msg_.header.seq = ++seq_;
    out_.Write(msg_);
    return rsoi::StepResult::kOk;
  }

 private:
  std::array<rsoi::InputPort<rsoi::msg::Wrench>*, 4> in_;
  rsoi::OutputPort<rsoi::msg::Wrench>& out_;
  rsoi::msg::Wrench msg_;
  std::uint64_t seq_ = 0;
  std::uint64_t conflicts_ = 0;
  char line_[160] = {};
};

}  // namespace

RSOI_PLUGIN(WrenchSelect, "wrench_select", "1.0.0")
