#include "hand.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace rsoi::scripted_operator {
namespace {

// Rate (1/s) at which a closed-loop indentation corrects the tool's depth error: slow against
// the master-slave loop's own dynamics, fast against an indentation of a fifth of a second.
constexpr double kToolCorrectionPerS = 30.0;

}  // namespace

void ScriptRunner::Start(const Eigen::Vector3d& handle) {
  started_ = true;
  x_ = handle;
  in_contact_ = false;
  touch_ = -1;
  Enter(0);
}

void ScriptRunner::Enter(std::size_t i) {
  while (i < script_->segments.size() && script_->segments[i].disabled) ++i;  // a refine's unused slots
  i_ = i;
  ticks_ = 0;
  start_ = x_;
  if (done()) return;
  const Segment& s = script_->segments[i_];
  duration_ = s.duration_s;
  if (s.kind == SegmentKind::kMove && duration_ <= 0.0) {
    duration_ = std::max((s.target - start_).norm() / s.speed_mps, 0.2);
  }
}

Eigen::Vector3d ScriptRunner::FreeOffset(const Segment& s, double t) const {
  const FreeWaves& w = script_->waves[s.free_index];
  // A sin^2 window starts and ends the movement at rest where it began.
  const double window = std::pow(std::sin(std::numbers::pi * std::clamp(t / s.duration_s, 0.0, 1.0)), 2);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) {
    for (int a = 0; a < 3; ++a)
      sum[a] += std::sin(2.0 * std::numbers::pi * w.frequency_hz[k][a] * t + w.phase_rad[k][a]);
  }
  return window * w.amplitude_m.cwiseProduct(sum) / 3.0;
}

bool ScriptRunner::TraceAt(const Segment& s, double travelled, Eigen::Vector2d* xy) const {
  for (std::size_t k = s.path_begin; k + 1 < s.path_end; ++k) {
    const Eigen::Vector2d a = script_->path[k];
    const Eigen::Vector2d b = script_->path[k + 1];
    const double len = (b - a).norm();
    if (travelled <= len) {
      *xy = len > 0 ? a + (b - a) * (travelled / len) : b;
      return true;
    }
    travelled -= len;
  }
  *xy = script_->path[s.path_end - 1];
  return false;
}

HandEvents ScriptRunner::Advance(const Eigen::Vector3d& handle, double felt_up_n, double contact_force_n,
                                 double trace_gain_mps_per_n, double dt) {
  HandEvents ev;
  if (done()) return ev;
  const Segment& s = script_->segments[i_];
  ++ticks_;
  const double t = static_cast<double>(ticks_) * dt;
  switch (s.kind) {
    case SegmentKind::kMove:
      if (s.lift && ticks_ == 1) {
        in_contact_ = false;
        ev.touch_ended = true;
      }
      x_ = start_ + (s.target - start_) * MinimumJerk(t / duration_);
      if (t >= duration_) Next();
      break;
    case SegmentKind::kHold:
      if (t >= duration_) Next();
      break;
    case SegmentKind::kDescend:
      // From rest to speed_mps over ramp_s: a step in the hand's speed jerks the master ahead of
      // the slave, and the teleoperator's coupling pushes back up, felt as contact in the air
      // (0.18 N at a 0.05 m/s step through position_position's 6 N s/m).
      x_.z() -= s.speed_mps * (s.ramp_s > 0.0 ? std::min(t / s.ramp_s, 1.0) : 1.0) * dt;
      if (felt_up_n > contact_force_n) {
        touch_ = s.touch;
        in_contact_ = true;
        contact_at_ = handle;
        tool_at_contact_ = handle.z() + (coupling_n_per_m_ > 0.0 ? felt_up_n / coupling_n_per_m_ : 0.0);
        anchor_ = x_;
        ev.contact_found = true;
        Next();
      } else if (start_.z() - x_.z() >= s.distance_m) {
        touch_ = s.touch;
        ev.no_contact = true;
        Enter(s.on_no_contact);
      }
      break;
    case SegmentKind::kIndent:
      if (s.closed_loop) {
        // The tool, not the hand, goes depth_m below where contact was felt. The hand does not see
        // the tool; it reads it off the handle and the felt force: the teleoperator's coupling
        // holds the tool felt / coupling above the handle. The hand moves at the indentation's rate
        // and corrects the estimated tool depth's error at kToolCorrectionPerS (which takes up the
        // give of its own spring and of the coupling under the tissue's push).
        const double tool = handle.z() + (coupling_n_per_m_ > 0.0 ? felt_up_n / coupling_n_per_m_ : 0.0);
        const double target = tool_at_contact_ - s.distance_m * std::min(t / duration_, 1.0);
        const double rate = t < duration_ ? -s.distance_m / duration_ : 0.0;
        x_.x() = anchor_.x();
        x_.y() = anchor_.y();
        x_.z() += (rate + kToolCorrectionPerS * (target - tool)) * dt;
      } else {
        x_ = anchor_ - Eigen::Vector3d::UnitZ() * s.distance_m * std::min(t / duration_, 1.0);
      }
      if (t >= duration_) Next();
      break;
    case SegmentKind::kTrace: {
      Eigen::Vector2d xy;
      const bool more = TraceAt(s, s.speed_mps * t, &xy);
      x_.x() = xy.x();
      x_.y() = xy.y();
      // Press harder when the surface pushes back less than the target force, and vice versa.
      x_.z() += trace_gain_mps_per_n * (felt_up_n - s.force_n) * dt;
      if (!more) Next();
      break;
    }
    case SegmentKind::kFree:
      x_ = start_ + FreeOffset(s, t);
      if (t >= duration_) Next();
      break;
    case SegmentKind::kRefine:
      Next();  // its slots were planned (enabled) before this tick, or stay disabled
      break;
  }
  ev.script_done = done();
  return ev;
}

}  // namespace rsoi::scripted_operator
