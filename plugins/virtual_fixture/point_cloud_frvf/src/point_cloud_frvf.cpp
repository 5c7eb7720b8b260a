// point_cloud_frvf: the forbidden-region virtual fixture of Yamamoto 2011 (4.2.8). The offline
// steps run on a worker thread when a new cloud arrives; the wall is swapped in at a fixed
// latency after the cloud was read, so runs stay deterministic. See README.md.
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>

#include <rsoi/rsoi.hpp>

#include "rsoi/frvf/fixture.hpp"

namespace {

namespace frvf = rsoi::frvf;
using rsoi::msg::PointCloudData;

// What the worker made of one cloud: the fixture and the `surface` message, or why not.
struct Built {
  std::unique_ptr<frvf::Fixture> fixture;
  std::shared_ptr<const PointCloudData> surface;
  std::size_t normal_fallbacks = 0;
  std::string error;
};

class PointCloudFrvf final : public rsoi::Component {
 public:
  PointCloudFrvf()
      : cloud_(DeclareInput<rsoi::msg::PointCloud>("cloud",
                                                   {.units = "m", .doc = "Forbidden-region cloud, robot frame."})),
        tool_cp_(DeclareInput<rsoi::msg::Pose>("tool_cp", {.units = "m", .doc = "Slave tool tip, robot frame."})),
        wrench_(
            DeclareOutput<rsoi::msg::Wrench>("wrench", {.units = "N", .doc = "Virtual-fixture force for the master."})),
        contact_(DeclareOutput<rsoi::msg::ContactEvent>(
            "contact", {.units = "m, N", .doc = "Beyond the wall; location = closest wall point; normal_force = -D."})),
        surface_(DeclareOutput<rsoi::msg::PointCloud>(
            "surface", {.units = "m", .doc = "The wall in use: filtered points and outward normals."})) {}

  ~PointCloudFrvf() override { StopWorker(); }

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    k_ = config.Get<double>("stiffness_n_per_m");
    const double b = config.Get<double>("device_damping_ns_per_m");
    const double period = dt();
    if (!(period > 0.0)) config.Fail("", "expected a periodic trigger (the stiffness bound needs the sampling period)");
    const double k_max = frvf::MaxStableStiffness(b, period);
    if (k_ > k_max) {
      std::ostringstream s;
      s << "expected at most 2 b / T = 2 * " << b << " N s/m / " << period << " s = " << k_max
        << " N/m (Colgate & Schenkel's passivity bound for a wall sampled at T on a device with damping b; lower "
           "the stiffness or raise device_damping_ns_per_m if the device really has more), got "
        << k_;
      config.Fail("stiffness_n_per_m", s.str());
    }
    params_.leaf_m = config.Get<double>("leaf_m");
    params_.neighbours = config.Get<int>("neighbours");
    params_.position_filter = config.Get<bool>("position_filter");
    params_.alpha = config.Get<double>("alpha");
    params_.position_mode = config.Get<std::string>("position_filter_axes") == "xyz"
                                ? frvf::PositionFilterMode::kXyz
                                : frvf::PositionFilterMode::kHeight;
    params_.normal_filter = config.Get<bool>("normal_filter");
    params_.area_weighted = config.Get<std::string>("normal_weighting") == "area";
    const std::string method = config.Get<std::string>("normal_method");
    params_.normal_method = method == "planes"      ? frvf::NormalMethod::kPlanes
                            : method == "plane_fit" ? frvf::NormalMethod::kPlaneFit
                                                    : frvf::NormalMethod::kMls;
    params_.normal_radius_m = config.Get<double>("normal_radius_m");
    params_.viewpoint.reset();
    if (config.Has("viewpoint")) params_.viewpoint = config.Get<Eigen::Vector3d>("viewpoint");
    params_.offset_m = config.Get<double>("offset_m");
    const Eigen::Vector3d up = config.Get<Eigen::Vector3d>("up");
    if (!(up.norm() > 1e-9)) config.Fail("up", "expected a non-zero vector, got [0, 0, 0]");
    params_.up = up.normalized();
    edge_margin_ = config.Get<double>("edge_margin_m");
    min_points_ = static_cast<std::size_t>(config.Get<int>("min_points"));
    if (params_.neighbours + 1 > static_cast<int>(min_points_)) {
      config.Fail("min_points", "expected at least neighbours + 1 = " + std::to_string(params_.neighbours + 1) +
                                    ", got " + std::to_string(min_points_));
    }
    latency_ns_ = static_cast<rsoi::TimeNs>(config.Get<double>("build_latency_s") * 1e9);
    wrench_msg_.header.frame_id = contact_msg_.header.frame_id = config.Get<std::string>("frame_id");
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    current_.reset();
    last_cloud_.reset();
    pending_ = false;
    hint_ = frvf::KdTree::kNone;
    refused_ = built_ = normal_fallbacks_ = 0;
    last_error_.clear();
    {
      std::lock_guard lock(mutex_);
      stop_ = false;
      job_.reset();
      job_id_ = done_id_ = 0;
      result_ = {};
    }
    worker_ = std::thread([this] { WorkerLoop(); });
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    AcceptCloud();
    if (pending_ && Now() >= due_) SwapIn();
    const bool tool_fresh = rsoi::IsFresh(tool_cp_.Read()) && tool_cp_.value().position.allFinite();
    frvf::Contact c;
    if (current_ && tool_fresh) {
      c = current_->Query(tool_cp_.value().position, hint_);
      hint_ = c.closest;
    }
    Publish(c);
    return rsoi::StepResult::kOk;
  }

  rsoi::CallbackReturn OnDeactivate() override {
    StopWorker();
    Log(rsoi::LogLevel::kInfo,
        "walls built: " + std::to_string(built_) + ", clouds refused: " + std::to_string(refused_) +
            ", normals with too few points in the radius (set to up): " + std::to_string(normal_fallbacks_) +
            (last_error_.empty() ? "" : " (last: " + last_error_ + ")"));
    current_.reset();
    return rsoi::CallbackReturn::kSuccess;
  }

  void OnSafeState() override { Publish(frvf::Contact{}); }

 private:
  // A new cloud buffer goes to the worker; a newer one replaces a job not yet taken.
  void AcceptCloud() {
    if (!rsoi::IsFresh(cloud_.Read())) return;
    const auto& data = cloud_.value().data;
    if (!data || data == last_cloud_) return;
    last_cloud_ = data;
    {
      std::lock_guard lock(mutex_);
      job_ = data;
      ++job_id_;
    }
    cv_.notify_all();
    pending_ = true;
    due_ = Now() + latency_ns_;
  }

  // Waits for the worker if it is late (deterministic swap time), then uses its result.
  void SwapIn() {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [this] { return done_id_ == job_id_; });
    pending_ = false;
    if (!result_.fixture) {
      ++refused_;
      last_error_.swap(result_.error);
      return;
    }
    ++built_;
    normal_fallbacks_ += result_.normal_fallbacks;
    trash_ = std::move(current_);  // freed by the worker, not here
    current_ = std::move(result_.fixture);
    surface_msg_.header.frame_id = cloud_.value().header.frame_id;  // the robot frame
    surface_msg_.header.stamp_ns = Now();
    surface_msg_.header.seq = built_;
    surface_msg_.data = std::move(result_.surface);
    lock.unlock();
    cv_.notify_all();
    hint_ = frvf::KdTree::kNone;
    surface_.Write(surface_msg_);
  }

  void WorkerLoop() {
    std::unique_lock lock(mutex_);
    for (;;) {
      cv_.wait(lock, [this] { return stop_ || job_ || trash_; });
      if (stop_) return;
      if (trash_) {
        auto old = std::move(trash_);
        lock.unlock();
        old.reset();
        lock.lock();
        continue;
      }
      const auto cloud = std::move(job_);
      const std::uint64_t id = job_id_;
      lock.unlock();
      Built built = Build(*cloud);
      lock.lock();
      if (id == job_id_) {  // else a newer cloud came meanwhile: build that one
        result_ = std::move(built);
        done_id_ = id;
        cv_.notify_all();
      }
    }
  }

  Built Build(const PointCloudData& cloud) const {
    Built out;
    try {
      std::vector<Eigen::Vector3d> pts;
      pts.reserve(cloud.size());
      for (const auto& p : cloud.xyz) {
        if (p.allFinite()) pts.push_back(p.cast<double>());
      }
      if (frvf::UniformDownsample(pts, params_.leaf_m).size() < min_points_) {
        out.error = "a cloud of " + std::to_string(pts.size()) +
                    " finite points keeps fewer than min_points = " + std::to_string(min_points_) +
                    " after downsampling";
        return out;
      }
      frvf::Surface s = frvf::Process(pts, params_);
      auto msg = std::make_shared<PointCloudData>();
      for (std::size_t i = 0; i < s.points.size(); ++i) {
        msg->xyz.push_back(s.points[i].cast<float>());
        msg->normals.push_back(s.normals[i].cast<float>());
      }
      out.surface = std::move(msg);
      out.normal_fallbacks = s.normal_fallbacks;
      out.fixture = std::make_unique<frvf::Fixture>(std::move(s), k_, edge_margin_);
    } catch (const std::exception& e) {
      out.error = e.what();
      out.fixture.reset();
    }
    return out;
  }

  void StopWorker() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (worker_.joinable()) worker_.join();
    trash_.reset();
  }

  void Publish(const frvf::Contact& c) {
    ++seq_;
    wrench_msg_.header.stamp_ns = contact_msg_.header.stamp_ns = Now();
    wrench_msg_.header.seq = contact_msg_.header.seq = seq_;
    wrench_msg_.force = c.force;
    contact_msg_.in_contact = c.inside;
    contact_msg_.location =
        current_ && c.closest != frvf::KdTree::kNone ? current_->surface().wall[c.closest] : Eigen::Vector3d::Zero();
    contact_msg_.normal_force = c.inside ? -c.distance : 0.0;
    wrench_.Write(wrench_msg_);
    contact_.Write(contact_msg_);
  }

  rsoi::InputPort<rsoi::msg::PointCloud>& cloud_;
  rsoi::InputPort<rsoi::msg::Pose>& tool_cp_;
  rsoi::OutputPort<rsoi::msg::Wrench>& wrench_;
  rsoi::OutputPort<rsoi::msg::ContactEvent>& contact_;
  rsoi::OutputPort<rsoi::msg::PointCloud>& surface_;

  frvf::OfflineParams params_;
  double k_ = 160.0;
  double edge_margin_ = 0.004;
  std::size_t min_points_ = 10;
  rsoi::TimeNs latency_ns_ = 0;

  // Control-loop state.
  std::unique_ptr<frvf::Fixture> current_;
  std::shared_ptr<const PointCloudData> last_cloud_;
  bool pending_ = false;
  rsoi::TimeNs due_ = 0;
  std::uint32_t hint_ = frvf::KdTree::kNone;
  std::uint64_t built_ = 0, refused_ = 0, normal_fallbacks_ = 0, seq_ = 0;
  std::string last_error_;
  rsoi::msg::Wrench wrench_msg_;
  rsoi::msg::ContactEvent contact_msg_;
  rsoi::msg::PointCloud surface_msg_;

  // Shared with the worker, under mutex_.
  std::mutex mutex_;
  std::condition_variable cv_;
  std::thread worker_;
  bool stop_ = false;
  std::shared_ptr<const PointCloudData> job_;
  std::uint64_t job_id_ = 0, done_id_ = 0;
  Built result_;
  std::unique_ptr<frvf::Fixture> trash_;
};

}  // namespace

RSOI_PLUGIN(PointCloudFrvf, "point_cloud_frvf", "1.0.0")
