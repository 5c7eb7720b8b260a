#pragma once
// The bridge component: its ports, settings and the tick-side state (see openigtlink_bridge.cpp).
#include <chrono>
#include <memory>
#include <string>

#include <rsoi/rsoi.hpp>

#include "network.hpp"

namespace rsoi::igtl_bridge {

enum Device : std::uint8_t {
  kPose,
  kPose2,
  kTransform,
  kTransform2,
  kImage,
  kImage2,
  kCloud,
  kContact,
  kEstimate,
  kMode
};

class OpenIgtLinkBridge final : public Component {
 public:
  OpenIgtLinkBridge()
      : pose_{&DeclareInput<msg::Pose>("pose", Opt("m, unit quaternion", "Sent as TRANSFORM (mm, RAS)")),
              &DeclareInput<msg::Pose>("pose_2", Opt("m, unit quaternion", "Sent as TRANSFORM (mm, RAS)"))},
        transform_{&DeclareInput<msg::Transform>("transform", Opt("m, unit quaternion", "Sent as TRANSFORM")),
                   &DeclareInput<msg::Transform>("transform_2", Opt("m, unit quaternion", "Sent as TRANSFORM"))},
        image_{&DeclareInput<msg::Image>("image", Opt("px", "Sent as IMAGE (rgb8, mono8, mono16)")),
               &DeclareInput<msg::Image>("image_2", Opt("px", "Sent as IMAGE (rgb8, mono8, mono16)"))},
        cloud_(DeclareInput<msg::PointCloud>("cloud", Opt("m", "Sent as POLYDATA (or POINT)"))),
        contact_(DeclareInput<msg::ContactEvent>("contact", Opt("m, N", "Contact onsets as POINT or STRING"))),
        estimate_(DeclareInput<msg::TissueEstimate>("estimate", Opt("N/m^n, m", "Palpations as POINT + POLYDATA"))),
        mode_ack_(DeclareInput<msg::ModeAck>("mode_ack", Opt("", "Mode changes as STRING and STATUS"))),
        received_{&DeclareOutput<msg::Transform>("received_transform", Opt("m, unit quaternion", "From peers")),
                  &DeclareOutput<msg::Transform>("received_transform_2", Opt("m, unit quaternion", "From peers"))},
        mode_command_(DeclareOutput<msg::ModeCommand>("mode_command", Opt("", "Mapped STRING commands"))) {}
  ~OpenIgtLinkBridge() override { StopNetwork(); }

 protected:
  CallbackReturn OnConfigure(const Config& config) override;
  CallbackReturn OnActivate() override {
    StopNetwork();
    counters_ = std::make_unique<Counters>();
    out_.Reset(handoff_depth_);
    in_.Reset(256);
    network_ = std::make_unique<Network>(s_, out_, in_, *counters_, [this](bool warning, const std::string& m) {
      Log(warning ? LogLevel::kWarn : LogLevel::kInfo, m);
    });
    network_->Start();
    port_ = network_->port();
    if (wait_for_clients_ > 0 && !network_->WaitForPeers(wait_for_clients_, wait_timeout_s_)) {
      Log(LogLevel::kWarn, "wait_for_clients: " + std::to_string(network_->peers()) + " of " +
                               std::to_string(wait_for_clients_) + " peer(s) after " + std::to_string(wait_timeout_s_) +
                               " s; running without them");
    }
    in_contact_ = false;
    palpating_ = false;
    return CallbackReturn::kSuccess;
  }
  StepResult OnStep() override;
  CallbackReturn OnDeactivate() override {
    const bool ran = network_ != nullptr;
    StopNetwork();  // flushes first, so the counters are final
    if (ran) Report();
    return CallbackReturn::kSuccess;
  }

 private:
  static PortOptions Opt(std::string units, std::string doc) {
    return PortOptions{.units = std::move(units), .doc = std::move(doc), .required = false};
  }
  TimeNs Stamp(TimeNs runtime) const {
    if (!wall_stamps_) return runtime;
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
        .count();
  }
  Outgoing* Slot(OutKind kind, std::uint8_t device, TimeNs stamp) {
    Outgoing* o = out_.Claim();
    if (o == nullptr) {
      ++counters_->handoff_drops;
      return nullptr;
    }
    o->kind = kind;
    o->device = device;
    o->stamp = Stamp(stamp);
    return o;
  }
  void SendPoses();
  void SendEstimates();
  void PublishIncoming();
  void Report();
  void StopNetwork() {
    if (network_) network_->Stop(flush_s_);
    network_.reset();
  }

  InputPort<msg::Pose>* pose_[2];
  InputPort<msg::Transform>* transform_[2];
  InputPort<msg::Image>* image_[2];
  InputPort<msg::PointCloud>& cloud_;
  InputPort<msg::ContactEvent>& contact_;
  InputPort<msg::TissueEstimate>& estimate_;
  InputPort<msg::ModeAck>& mode_ack_;
  OutputPort<msg::Transform>* received_[2];
  OutputPort<msg::ModeCommand>& mode_command_;

  Settings s_;
  std::size_t handoff_depth_ = 4096;
  int port_ = 0;
  int wait_for_clients_ = 0;
  double wait_timeout_s_ = 10.0;
  double await_input_s_ = 0.0;
  double flush_s_ = 0.5;
  bool wall_stamps_ = true;
  bool use_stiffness_index_ = false;
  SpscRing<Outgoing> out_;
  SpscRing<Incoming> in_;
  std::unique_ptr<Counters> counters_ = std::make_unique<Counters>();
  std::unique_ptr<Network> network_;
  msg::Transform received_value_;
  msg::ModeCommand command_value_;
  std::uint64_t next_request_id_ = 1;
  bool in_contact_ = false;
  std::uint32_t contacts_ = 0;
  // The palpation in progress (TissueEstimate in_contact from rising to falling edge).
  bool palpating_ = false;
  bool have_k_ = false;
  double k_ = 0.0;
  Eigen::Vector3d palpation_at_ = Eigen::Vector3d::Zero();
  std::uint32_t palpations_ = 0;
};

}  // namespace rsoi::igtl_bridge
