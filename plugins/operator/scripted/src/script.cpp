#include "script.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

namespace rsoi::scripted_operator {
namespace {

Eigen::Vector2d Vec2(const Config& c, std::string_view key) {
  const auto v = c.Get<std::vector<double>>(key);
  if (v.size() != 2) c.Fail(key, "expected 2 numbers");
  return {v[0], v[1]};
}

double Positive(const Config& c, std::string_view key, double fallback) {
  const double v = c.Get<double>(key, fallback);
  if (!(v > 0)) c.Fail(key, "expected a number > 0");
  return v;
}

/// The touch parameters shared by palpate, raster and trace.
struct Touch {
  double move_speed;
  double descend_speed;
  double max_descent;
  double depth;
  double indent_time;
  double hold_time;
  double lift_time;
  double descend_ramp;
  bool closed_loop;
};

Touch TouchOf(const Config& c) {
  return {Positive(c, "move_speed_mps", 0.05),     Positive(c, "descend_speed_mps", 0.01),
          Positive(c, "max_descent_m", 0.03),      Positive(c, "depth_m", 0.004),
          Positive(c, "indent_time_s", 1.0),       c.Get<double>("hold_s", 0.5),
          Positive(c, "lift_time_s", 0.6),         c.Get<double>("descend_ramp_s", 0.0),
          c.Get<bool>("indent_closed_loop", false)};
}

Segment Move(const Eigen::Vector3d& to, double speed, double duration = 0.0) {
  Segment s;
  s.kind = SegmentKind::kMove;
  s.target = to;
  s.speed_mps = speed;
  s.duration_s = duration;
  return s;
}

/// Move above `above`, descend until contact; returns the index of the descend segment.
std::size_t Approach(Script& out, const Eigen::Vector3d& above, const Touch& t) {
  out.segments.push_back(Move(above, t.move_speed));
  Segment d;
  d.kind = SegmentKind::kDescend;
  d.speed_mps = t.descend_speed;
  d.distance_m = t.max_descent;
  d.ramp_s = t.descend_ramp;
  d.touch = out.touches++;
  out.segments.push_back(d);
  return out.segments.size() - 1;
}

void Lift(Script& out, std::size_t descend, const Eigen::Vector3d& to, const Touch& t) {
  Segment lift = Move(to, 0.0, t.lift_time);
  lift.lift = true;
  out.segments.push_back(lift);
  out.segments[descend].on_no_contact = out.segments.size() - 1;
}

void Palpate(Script& out, const Eigen::Vector3d& above, const Touch& t) {
  const std::size_t descend = Approach(out, above, t);
  Segment indent;
  indent.kind = SegmentKind::kIndent;
  indent.distance_m = t.depth;
  indent.duration_s = t.indent_time;
  indent.closed_loop = t.closed_loop;
  out.segments.push_back(indent);
  Segment hold;
  hold.duration_s = t.hold_time;
  out.segments.push_back(hold);
  Lift(out, descend, above, t);
}

// Reserves max_points palpation slots, disabled until the step is planned (ScriptRunner skips them).
void RefineStep(Script& out, const Config& step, const Touch& t) {
  Refine r;
  r.corner = step.Get<Eigen::Vector3d>("corner");
  r.spacing_m = Positive(step, "spacing_m", 0.0035);
  r.margin_m = step.Get<double>("margin_m", r.spacing_m);
  if (!(r.margin_m >= 0.0)) step.Fail("margin_m", "expected a number >= 0");
  r.level = step.Get<double>("level", 0.5);
  if (!(r.level > 0.0 && r.level < 1.0)) step.Fail("level", "expected a number in (0, 1)");
  r.min_coverage = step.Get<double>("min_coverage", 0.5);
  const auto roi = step.Get<std::vector<double>>("roi_m", {0.0, 0.0, 0.1, 0.1});
  if (roi.size() != 4 || !(roi[2] > roi[0]) || !(roi[3] > roi[1])) {
    step.Fail("roi_m", "expected [x_min, y_min, x_max, y_max] with x_max > x_min and y_max > y_min");
  }
  std::copy(roi.begin(), roi.end(), r.roi_m.begin());
  r.texel_m = Positive(step, "texel_m", 0.0005);
  const int max_points = step.Get<int>("max_points", 64);
  if (max_points < 1) step.Fail("max_points", "expected an integer >= 1");
  for (std::size_t k = 1; k < out.segments.size(); ++k) {  // every touch so far starts above its point
    if (out.segments[k].kind == SegmentKind::kDescend && out.segments[k - 1].kind == SegmentKind::kMove) {
      r.earlier.push_back(out.segments[k - 1].target.head<2>());
    }
  }
  Segment marker;
  marker.kind = SegmentKind::kRefine;
  marker.refine_index = out.refines.size();
  out.segments.push_back(marker);
  r.first_slot = out.segments.size();
  r.slots = static_cast<std::size_t>(max_points);
  for (int k = 0; k < max_points; ++k) Palpate(out, r.corner, t);
  for (std::size_t k = r.first_slot; k < out.segments.size(); ++k) out.segments[k].disabled = true;
  out.refines.push_back(std::move(r));
}

void Raster(Script& out, const Config& step, const Touch& t) {
  const Eigen::Vector3d corner = step.Get<Eigen::Vector3d>("corner");
  const Eigen::Vector2d size = Vec2(step, "size_m");
  const auto counts = step.Get<std::vector<int>>("counts");
  if (counts.size() != 2 || counts[0] < 1 || counts[1] < 1) step.Fail("counts", "expected 2 integers >= 1");
  for (int j = 0; j < counts[1]; ++j) {
    for (int k = 0; k < counts[0]; ++k) {
      const int i = j % 2 == 0 ? k : counts[0] - 1 - k;  // serpentine
      const double fx = counts[0] > 1 ? static_cast<double>(i) / (counts[0] - 1) : 0.0;
      const double fy = counts[1] > 1 ? static_cast<double>(j) / (counts[1] - 1) : 0.0;
      Palpate(out, corner + Eigen::Vector3d(fx * size.x(), fy * size.y(), 0.0), t);
    }
  }
}

void Trace(Script& out, const Config& step, const Touch& t) {
  const auto points = step.Get<std::vector<Config>>("path");
  if (points.size() < 2) step.Fail("path", "expected at least 2 points");
  const double z = step.Get<double>("z");
  Segment trace;
  trace.kind = SegmentKind::kTrace;
  trace.path_begin = out.path.size();
  for (const Config& p : points) {
    const auto v = p.As<std::vector<double>>();
    if (v.size() != 2) step.Fail("path", "every point is [x, y]");
    out.path.emplace_back(v[0], v[1]);
  }
  trace.path_end = out.path.size();
  trace.speed_mps = Positive(step, "speed_mps", 0.01);
  trace.force_n = Positive(step, "force_n", 0.5);
  const std::size_t descend = Approach(out, {out.path[trace.path_begin].x(), out.path[trace.path_begin].y(), z}, t);
  out.segments.push_back(trace);
  Lift(out, descend, {out.path.back().x(), out.path.back().y(), z}, t);
}

void Free(Script& out, const Config& step, std::mt19937_64& rng) {
  Segment s;
  s.kind = SegmentKind::kFree;
  s.duration_s = Positive(step, "duration_s", 2.0);
  const double bandwidth = Positive(step, "bandwidth_hz", 1.0);
  FreeWaves w;
  w.amplitude_m = step.Get<Eigen::Vector3d>("amplitude_m");
  std::uniform_real_distribution<double> freq(0.3 * bandwidth, bandwidth);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * std::numbers::pi);
  for (int k = 0; k < 3; ++k) {
    for (int axis = 0; axis < 3; ++axis) {
      w.frequency_hz[k][axis] = freq(rng);
      w.phase_rad[k][axis] = phase(rng);
    }
  }
  s.free_index = out.waves.size();
  out.waves.push_back(w);
  out.segments.push_back(s);
}

}  // namespace

double MinimumJerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

Script ParseScript(const Config& config, std::uint64_t seed) {
  Script out;
  std::mt19937_64 rng(seed);
  for (const Config& step : config.Get<std::vector<Config>>("script")) {
    const std::string action = step.Get<std::string>("action");
    if (action == "move") {
      out.segments.push_back(Move(step.Get<Eigen::Vector3d>("to"), Positive(step, "speed_mps", 0.05),
                                  step.Get<double>("duration_s", 0.0)));
    } else if (action == "hold") {
      Segment s;
      s.duration_s = Positive(step, "duration_s", 1.0);
      out.segments.push_back(s);
    } else if (action == "palpate") {
      Palpate(out, step.Get<Eigen::Vector3d>("at"), TouchOf(step));
    } else if (action == "raster") {
      Raster(out, step, TouchOf(step));
    } else if (action == "trace") {
      Trace(out, step, TouchOf(step));
    } else if (action == "free") {
      Free(out, step, rng);
    } else if (action == "refine") {
      RefineStep(out, step, TouchOf(step));
    } else {
      step.Fail("action", "expected one of move, hold, palpate, raster, trace, free, refine; got \"" + action + "\"");
    }
  }
  return out;
}

}  // namespace rsoi::scripted_operator
