// scripted: an operator's hand on the master. The hand follows a scripted trajectory (move,
// palpate, raster-palpate, trace, free movement) and is a stiff spring-damper from that desired
// position to the master's handle; the force it applies goes to the master's external_wrench.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <rsoi/rsoi.hpp>

#include "hand.hpp"

namespace {

class Scripted final : public rsoi::Component {
 public:
  Scripted()
      : master_cp_(DeclareInput<rsoi::msg::Pose>("master_cp",
                                                 {.units = "m", .doc = "Master measured_cp (where the handle is)."})),
        master_cv_(DeclareInput<rsoi::msg::Twist>("master_cv",
                                                  {.units = "m/s", .doc = "Master measured_cv.", .required = false})),
        felt_cf_(DeclareInput<rsoi::msg::Wrench>(
            "felt_cf",
            {.units = "N", .doc = "Force the master applies to the hand (its measured_cf).", .required = false})),
        map_values_(DeclareInput<rsoi::msg::Image>(
            "map_values", {.units = "N/m^n, 1",
                           .doc = "The stiffness map the operator sees (stiffness_map.map_values), for refine steps.",
                           .required = false})),
        local_to_robot_(DeclareInput<rsoi::msg::Transform>(
            "local_to_robot",
            {.units = "m", .doc = "Pose of the map's local frame (stiffness_map's).", .required = false})),
        hand_wrench_(DeclareOutput<rsoi::msg::Wrench>(
            "hand_wrench", {.units = "N", .doc = "Force of the hand on the master (to its external_wrench)."})),
        desired_cp_(DeclareOutput<rsoi::msg::Pose>("desired_cp", {.units = "m", .doc = "Where the hand means to be."})),
        palpation_(DeclareOutput<rsoi::msg::ContactEvent>(
            "palpation",
            {.units = "N",
             .doc = "In contact between feeling the surface and lifting; where it was felt; the felt force."})) {}

 protected:
  rsoi::CallbackReturn OnConfigure(const rsoi::Config& config) override {
    stiffness_ = config.Get<double>("hand_stiffness_n_per_m");
    damping_ = config.Get<double>("hand_damping_ns_per_m");
    contact_force_ = config.Get<double>("contact_force_n");
    trace_gain_ = config.Get<double>("trace_gain_mps_per_n");
    coupling_ = config.Get<double>("coupling_stiffness_n_per_m");
    script_ = rsoi::scripted_operator::ParseScript(config, config.Get<std::uint64_t>("seed", seed()));
    runner_ = rsoi::scripted_operator::ScriptRunner(&script_, coupling_);
    if (!script_.refines.empty() && !map_values_.connected()) {
      config.Fail("script",
                  "a refine step palpates around what the stiffness map shows: connect map_values "
                  "(stiffness_map.map_values)");
    }
    // Planning a refine step allocates nothing: its buffers are sized here, for the largest map
    // and lattice it can meet.
    std::size_t texels = 0;
    std::size_t lattice = 0;
    for (const auto& r : script_.refines) {
      const double w = r.roi_m[2] - r.roi_m[0];
      const double h = r.roi_m[3] - r.roi_m[1];
      texels = std::max(texels, static_cast<std::size_t>(std::ceil(w / r.texel_m) * std::ceil(h / r.texel_m)));
      lattice = std::max(lattice, static_cast<std::size_t>((w / r.spacing_m + 3.0) * (h / r.spacing_m + 3.0)));
    }
    values_.reserve(texels);
    candidates_.reserve(lattice);
    const std::string frame = config.Get<std::string>("frame_id");
    wrench_.header.frame_id = desired_.header.frame_id = contact_.header.frame_id = frame;
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::CallbackReturn OnActivate() override {
    runner_ = rsoi::scripted_operator::ScriptRunner(&script_, coupling_);
    previous_.setZero();
    touches_ = missed_ = 0;
    stale_steps_ = 0;
    first_miss_s_ = 0.0;
    done_s_ = -1.0;
    refined_ = 0;
    refine_note_ = "";
    planned_ = false;
    local_ = Eigen::Isometry3d::Identity();
    return rsoi::CallbackReturn::kSuccess;
  }

  rsoi::StepResult OnStep() override {
    const bool have_cp = rsoi::IsFresh(master_cp_.Read());
    const bool have_cv = master_cv_.connected() && rsoi::IsFresh(master_cv_.Read());
    const bool have_felt = felt_cf_.connected() && rsoi::IsFresh(felt_cf_.Read());
    if (!have_cp) {
      // The hand lets go and the script waits until it sees the handle again.
      ++stale_steps_;
      wrench_.force.setZero();
      Publish(false);
      return rsoi::StepResult::kOk;
    }
    const Eigen::Vector3d handle = master_cp_.value().position;
    if (!runner_.started()) {
      runner_.Start(handle);
      previous_ = handle;
    }
    if (map_values_.connected()) (void)map_values_.Read();  // the latest map is kept by the port
    if (local_to_robot_.connected() && rsoi::IsFresh(local_to_robot_.Read())) {
      const auto& t = local_to_robot_.value();
      if (t.translation.allFinite() && t.rotation.coeffs().allFinite() && t.rotation.norm() > 0.5) {
        local_ = t.ToIsometry();
        local_.linear() = t.rotation.normalized().toRotationMatrix();
      }
    }
    if (!runner_.done() && script_.segments[runner_.segment()].kind == rsoi::scripted_operator::SegmentKind::kRefine) {
      Plan(script_.refines[script_.segments[runner_.segment()].refine_index]);
    }
    const double felt_up = have_felt ? felt_cf_.value().force.z() : 0.0;
    const auto ev = runner_.Advance(handle, felt_up, contact_force_, trace_gain_, dt());
    Report(ev);
    const Eigen::Vector3d v_desired = (runner_.desired() - previous_) / dt();
    previous_ = runner_.desired();
    const Eigen::Vector3d v_handle = have_cv ? master_cv_.value().linear : Eigen::Vector3d::Zero();
    wrench_.force = stiffness_ * (runner_.desired() - handle) + damping_ * (v_desired - v_handle);
    contact_.normal_force = felt_up;
    Publish(true);
    return rsoi::StepResult::kOk;
  }

 private:
  /// A refine step, when it is reached: the region the map shows as hard is where the covered
  /// texels' value reaches level x (peak - median) above their median (the map's background: the
  /// lump is small against the palpated area; at level 1/2 the map's half maximum). Its bounding
  /// box in the robot frame (the master's: position_scale 1), widened by margin_m, is palpated at
  /// the lattice points corner + spacing_m (i, j) inside it that no earlier step palpated, in
  /// serpentine rows; at most max_points, the nearest to the region's centroid. No map, or a map
  /// without contrast: nothing (the slots stay disabled).
  void Plan(rsoi::scripted_operator::Refine& r) {
    using rsoi::scripted_operator::Refine;
    for (std::size_t k = 0; k < r.slots * Refine::kSlotSegments; ++k)
      script_.segments[r.first_slot + k].disabled = true;
    const rsoi::msg::Image& m = map_values_.value();
    const int cols = static_cast<int>(std::ceil((r.roi_m[2] - r.roi_m[0]) / r.texel_m - 1e-9));
    const int rows = static_cast<int>(std::ceil((r.roi_m[3] - r.roi_m[1]) / r.texel_m - 1e-9));
    if (m.empty() || m.encoding != "32FC2" || static_cast<int>(m.width) != cols || static_cast<int>(m.height) != rows ||
        m.stride < 8 * m.width || m.data->size() < static_cast<std::size_t>(m.stride) * m.height) {
      refine_note_ = "no map of roi_m / texel_m's size received: nothing refined";
      return;
    }
    auto texel = [&](int c, int y) {
      const float* p = reinterpret_cast<const float*>(m.data->data() + static_cast<std::size_t>(y) * m.stride) + 2 * c;
      return std::pair<float, float>(p[0], p[1]);
    };
    values_.clear();
    for (int y = 0; y < rows; ++y) {
      for (int c = 0; c < cols; ++c) {
        const auto [k, h] = texel(c, y);
        if (h >= r.min_coverage && std::isfinite(k)) values_.push_back(k);
      }
    }
    if (values_.size() < 2) {
      refine_note_ = "the map covers nothing yet: nothing refined";
      return;
    }
    const auto middle = values_.begin() + static_cast<std::ptrdiff_t>(values_.size() / 2);
    std::nth_element(values_.begin(), middle, values_.end());
    const double median = *middle;
    const double peak = *std::max_element(values_.begin(), values_.end());
    if (!(peak > median)) {
      refine_note_ = "the map shows no contrast: nothing refined";
      return;
    }
    threshold_ = median + r.level * (peak - median);
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY);
    Eigen::Vector2d hi = Eigen::Vector2d::Constant(-INFINITY);
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    std::size_t n = 0;
    for (int y = 0; y < rows; ++y) {
      for (int c = 0; c < cols; ++c) {
        const auto [k, h] = texel(c, y);
        if (!(h >= r.min_coverage && k >= threshold_)) continue;
        const Eigen::Vector3d local(r.roi_m[0] + (c + 0.5) * r.texel_m, r.roi_m[1] + (y + 0.5) * r.texel_m, 0.0);
        const Eigen::Vector2d p = (local_ * local).head<2>();
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
        sum += p;
        ++n;
      }
    }
    centroid_ = sum / static_cast<double>(n);
    lo -= Eigen::Vector2d::Constant(r.margin_m);
    hi += Eigen::Vector2d::Constant(r.margin_m);
    const Eigen::Vector2d corner = r.corner.head<2>();
    const int i0 = static_cast<int>(std::ceil((lo.x() - corner.x()) / r.spacing_m - 1e-9));
    const int i1 = static_cast<int>(std::floor((hi.x() - corner.x()) / r.spacing_m + 1e-9));
    const int j0 = static_cast<int>(std::ceil((lo.y() - corner.y()) / r.spacing_m - 1e-9));
    const int j1 = static_cast<int>(std::floor((hi.y() - corner.y()) / r.spacing_m + 1e-9));
    candidates_.clear();
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1 && candidates_.size() < candidates_.capacity(); ++i) {
        const Eigen::Vector2d p = corner + r.spacing_m * Eigen::Vector2d(i, j);
        const bool palpated = std::any_of(r.earlier.begin(), r.earlier.end(), [&](const Eigen::Vector2d& e) {
          return (e - p).norm() < 0.25 * r.spacing_m;
        });
        if (!palpated) candidates_.push_back({i, j});
      }
    }
    auto distance = [&](const Lattice& a) {
      return (corner + r.spacing_m * Eigen::Vector2d(a.i, a.j) - centroid_).squaredNorm();
    };
    if (candidates_.size() > r.slots) {
      std::nth_element(candidates_.begin(), candidates_.begin() + static_cast<std::ptrdiff_t>(r.slots),
                       candidates_.end(),
                       [&](const Lattice& a, const Lattice& b) { return distance(a) < distance(b); });
      candidates_.resize(r.slots);
    }
    // Serpentine rows, as a raster.
    std::sort(candidates_.begin(), candidates_.end(), [&](const Lattice& a, const Lattice& b) {
      if (a.j != b.j) return a.j < b.j;
      return ((a.j - j0) % 2 == 0) ? a.i < b.i : a.i > b.i;
    });
    for (std::size_t k = 0; k < candidates_.size(); ++k) {
      const Eigen::Vector2d p = corner + r.spacing_m * Eigen::Vector2d(candidates_[k].i, candidates_[k].j);
      const Eigen::Vector3d above(p.x(), p.y(), r.corner.z());
      const std::size_t first = r.first_slot + k * Refine::kSlotSegments;
      script_.segments[first].target = above;                              // move above it
      script_.segments[first + Refine::kSlotSegments - 1].target = above;  // and lift back there
      for (std::size_t s = 0; s < Refine::kSlotSegments; ++s) script_.segments[first + s].disabled = false;
    }
    refined_ += static_cast<int>(candidates_.size());
    planned_ = true;
  }

  /// Counted while stepping, logged at deactivation (logging allocates; stepping must not). The
  /// palpation port reports each touch as it happens.
  void Report(const rsoi::scripted_operator::HandEvents& ev) {
    if (ev.contact_found) ++touches_;
    if (ev.no_contact) {
      if (missed_++ == 0) first_miss_s_ = rsoi::ToSeconds(Now());
    }
    if (ev.script_done) done_s_ = rsoi::ToSeconds(Now());
  }

  rsoi::CallbackReturn OnDeactivate() override {
    std::snprintf(line_, sizeof line_,
                  "%d contact(s) felt; %d descent(s) found nothing; %llu step(s) with master_cp stale or absent (hand "
                  "off); script %s",
                  touches_, missed_, static_cast<unsigned long long>(stale_steps_),
                  done_s_ >= 0 ? "finished" : "not finished");
    Log(missed_ > 0 ? rsoi::LogLevel::kWarn : rsoi::LogLevel::kInfo, line_);
    if (!script_.refines.empty()) {
      if (planned_) {
        std::snprintf(line_, sizeof line_,
                      "refine: %d point(s) palpated around (%.4f, %.4f) m, where the map reached %.6g", refined_,
                      centroid_.x(), centroid_.y(), threshold_);
      } else {
        std::snprintf(line_, sizeof line_, "refine: %s", refine_note_);
      }
      Log(rsoi::LogLevel::kInfo, line_);
    }
    if (missed_ > 0) {
      std::snprintf(line_, sizeof line_, "the first descent that found nothing ended at t=%.3f s", first_miss_s_);
      Log(rsoi::LogLevel::kWarn, line_);
    }
    return rsoi::CallbackReturn::kSuccess;
  }

  void Publish(bool hand_on) {
    const rsoi::TimeNs now = Now();
    ++seq_;
    for (rsoi::msg::Header* h : {&wrench_.header, &desired_.header, &contact_.header}) {
      h->stamp_ns = now;
      h->seq = seq_;
    }
    desired_.position = runner_.desired();
    contact_.in_contact = hand_on && runner_.in_contact();
    contact_.location = runner_.contact_location();
    hand_wrench_.Write(wrench_);
    desired_cp_.Write(desired_);
    palpation_.Write(contact_);
  }

  rsoi::InputPort<rsoi::msg::Pose>& master_cp_;
  rsoi::InputPort<rsoi::msg::Twist>& master_cv_;
  rsoi::InputPort<rsoi::msg::Wrench>& felt_cf_;
  rsoi::InputPort<rsoi::msg::Image>& map_values_;
  rsoi::InputPort<rsoi::msg::Transform>& local_to_robot_;
  rsoi::OutputPort<rsoi::msg::Wrench>& hand_wrench_;
  rsoi::OutputPort<rsoi::msg::Pose>& desired_cp_;
  rsoi::OutputPort<rsoi::msg::ContactEvent>& palpation_;
  double stiffness_ = 0.0;
  double damping_ = 0.0;
  double contact_force_ = 0.0;
  double trace_gain_ = 0.0;
  double coupling_ = 0.0;
  rsoi::scripted_operator::Script script_;
  rsoi::scripted_operator::ScriptRunner runner_;
  int touches_ = 0;
  int missed_ = 0;
  std::uint64_t stale_steps_ = 0;
  double first_miss_s_ = 0.0;
  double done_s_ = -1.0;
  Eigen::Vector3d previous_ = Eigen::Vector3d::Zero();
  std::uint64_t seq_ = 0;
  char line_[200] = {};
  struct Lattice {
    int i = 0;
    int j = 0;
  };
  std::vector<float> values_;        // a refine's covered texels (reserved at configure)
  std::vector<Lattice> candidates_;  // a refine's lattice points (reserved at configure)
  Eigen::Isometry3d local_ = Eigen::Isometry3d::Identity();
  int refined_ = 0;
  const char* refine_note_ = "";  // why the last refine planned nothing
  bool planned_ = false;
  double threshold_ = 0.0;
  Eigen::Vector2d centroid_ = Eigen::Vector2d::Zero();
  rsoi::msg::Wrench wrench_;
  rsoi::msg::Pose desired_;
  rsoi::msg::ContactEvent contact_;
};

}  // namespace

RSOI_PLUGIN(Scripted, "scripted", "1.0.0")
