// test_igtl_scene: known values of every type the OpenIGTLink bridge sends, at known steps.
#include <rsoi/rsoi.hpp>

namespace {
using namespace rsoi;

class IgtlScene final : public Component {
 public:
  IgtlScene()
      : pose_(DeclareOutput<msg::Pose>("pose", {.units = "m"})),
        image_(DeclareOutput<msg::Image>("image", {.units = "px"})),
        cloud_(DeclareOutput<msg::PointCloud>("cloud", {.units = "m"})),
        contact_(DeclareOutput<msg::ContactEvent>("contact", {.units = "m, N"})),
        estimate_(DeclareOutput<msg::TissueEstimate>("estimate", {.units = "N/m"})),
        ack_(DeclareOutput<msg::ModeAck>("mode_ack")) {}

 protected:
  CallbackReturn OnConfigure(const Config& c) override {
    const auto p = c.Get<std::vector<double>>("position_m", {0.01, 0.02, 0.03});
    const auto q = c.Get<std::vector<double>>("rotation_xyzw", {0, 0, 0, 1});
    pose_msg_.position = Eigen::Vector3d(p[0], p[1], p[2]);
    pose_msg_.orientation = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized();
    width_ = static_cast<std::uint32_t>(c.Get<int>("width", 64));
    height_ = static_cast<std::uint32_t>(c.Get<int>("height", 48));
    every_ = static_cast<std::uint64_t>(c.Get<int>("image_every", 10));
    const std::string only = c.Get<std::string>("encoding", "cycle");
    only_ = only == "rgb8" ? 0 : only == "mono8" ? 1 : only == "mono16" ? 2 : -1;
    // One immutable buffer per encoding, made here and shared by every image written.
    static constexpr const char* kEnc[] = {"rgb8", "mono8", "mono16"};
    static constexpr std::uint32_t kBytes[] = {3, 1, 2};
    for (std::size_t e = 0; e < 3; ++e) {
      msg::Image& im = images_by_encoding_[e];
      im.width = width_;
      im.height = height_;
      im.encoding = kEnc[e];
      im.stride = width_ * kBytes[e] + 4;  // padded rows: the bridge must send width * pixel bytes
      auto data = std::make_shared<std::vector<std::uint8_t>>(static_cast<std::size_t>(im.stride) * height_);
      for (std::size_t i = 0; i < data->size(); ++i) (*data)[i] = static_cast<std::uint8_t>(i * 7 + e);
      im.data = data;
    }
    step_ = 0;
    images_ = 0;
    return CallbackReturn::kSuccess;
  }
  StepResult OnStep() override {
    ++step_;
    pose_msg_.header.stamp_ns = Now();
    pose_msg_.header.seq = step_;
    pose_.Write(pose_msg_);
    if ((step_ - 1) % every_ == 0) {
      const std::size_t e = only_ >= 0 ? static_cast<std::size_t>(only_) : images_++ % 3;
      msg::Image im = images_by_encoding_[e];
      im.header.stamp_ns = Now();
      image_.Write(im);
    }
    if (step_ == 2) {
      auto d = std::make_shared<msg::PointCloudData>();
      d->xyz = {{0.001f, 0.002f, 0.003f}, {0.004f, 0.005f, 0.006f}, {0.007f, 0.008f, 0.009f}};
      d->rgb = {{{255, 0, 0}}, {{0, 255, 0}}, {{0, 0, 255}}};
      msg::PointCloud c;
      c.header.stamp_ns = Now();
      c.data = d;
      cloud_.Write(c);
    }
    const bool touching = step_ >= 3 && step_ <= 5;
    msg::ContactEvent ce;
    ce.header.stamp_ns = Now();
    ce.in_contact = touching;
    ce.location = Eigen::Vector3d(0.01, 0.02, 0.03);
    ce.normal_force = touching ? 0.5 : 0.0;
    contact_.Write(ce);
    msg::TissueEstimate te;
    te.header.stamp_ns = Now();
    te.in_contact = touching;
    te.contact_location = ce.location;
    te.stiffness = 1234.5;
    te.converged = true;
    estimate_.Write(te);
    if (step_ == 4) {
      msg::ModeAck a;
      a.header.stamp_ns = Now();
      a.request_id = 7;
      a.mode = "palpation";
      a.previous_mode = "idle";
      a.success = true;
      ack_.Write(a);
    }
    return StepResult::kOk;
  }

 private:
  OutputPort<msg::Pose>& pose_;
  OutputPort<msg::Image>& image_;
  OutputPort<msg::PointCloud>& cloud_;
  OutputPort<msg::ContactEvent>& contact_;
  OutputPort<msg::TissueEstimate>& estimate_;
  OutputPort<msg::ModeAck>& ack_;
  msg::Pose pose_msg_;
  std::uint32_t width_ = 64, height_ = 48;
  std::uint64_t every_ = 10, step_ = 0, images_ = 0;
  int only_ = -1;
  msg::Image images_by_encoding_[3];
};
}  // namespace

RSOI_PLUGIN(IgtlScene, "test_igtl_scene", "1.0.0")
