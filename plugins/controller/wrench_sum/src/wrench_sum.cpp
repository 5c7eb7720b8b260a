// wrench_sum: primary + optional wrenches, for a device with a single force input. See README.md.
#include <array>

#include <rsoi/rsoi.hpp>

namespace {

class WrenchSum final : public rsoi::Component {
 public:
  WrenchSum()
      : primary_(
            DeclareInput<rsoi::msg::Wrench>("primary", {.units = "N", .doc = "Main force command; gates the output."})),
        adds_{&DeclareInput<rsoi::msg::Wrench>("add0", {.units = "N", .doc = "Added while fresh.", .required = false}),
              &DeclareInput<rsoi::msg::Wrench>("add1", {.units = "N", .doc = "Added while fresh.", .required = false}),
              &DeclareInput<rsoi::msg::Wrench>("add2", {.units = "N", .doc = "Added while fresh.", .required = false})},
        sum_(DeclareOutput<rsoi::msg::Wrench>("sum", {.units = "N", .doc = "primary + fresh add inputs."})) {}

 protected:
  rsoi::StepResult OnStep() override {
    const bool primary_ok = rsoi::IsFresh(primary_.Read()) && Finite(primary_.value());
    msg_.force.setZero();
    msg_.torque.setZero();
    for (auto* in : adds_) {
      if (rsoi::IsFresh(in->Read()) && Finite(in->value())) {
        msg_.force += in->value().force;
        msg_.torque += in->value().torque;
      }
    }
    if (!primary_ok) return rsoi::StepResult::kOk;  // the device sees its command go stale
    msg_.force += primary_.value().force;
    msg_.torque += primary_.value().torque;
    msg_.header.frame_id = primary_.value().header.frame_id;
    msg_.header.stamp_ns = Now();
    msg_.header.seq = ++seq_;
    sum_.Write(msg_);
    return rsoi::StepResult::kOk;
  }

 private:
  static bool Finite(const rsoi::msg::Wrench& w) { return w.force.allFinite() && w.torque.allFinite(); }

  rsoi::InputPort<rsoi::msg::Wrench>& primary_;
  std::array<rsoi::InputPort<rsoi::msg::Wrench>*, 3> adds_;
  rsoi::OutputPort<rsoi::msg::Wrench>& sum_;
  rsoi::msg::Wrench msg_;
  std::uint64_t seq_ = 0;
};

}  // namespace

RSOI_PLUGIN(WrenchSum, "wrench_sum", "1.0.0")
