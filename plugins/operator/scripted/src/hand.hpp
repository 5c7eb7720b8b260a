#pragma once
/// @file
/// Runs a Script: one Advance() per tick gives the hand's desired position. The hand itself is a
/// spring-damper from that position to the master's handle (the component applies it).

#include <cstdint>

#include "script.hpp"

namespace rsoi::scripted_operator {

/// What happened in one Advance(), for the component to report.
struct HandEvents {
  bool contact_found = false;  ///< a descent felt the surface this tick
  bool no_contact = false;     ///< a descent gave up this tick
  bool touch_ended = false;    ///< a lift began this tick
  bool script_done = false;    ///< the last segment ended this tick
};

class ScriptRunner {
 public:
  /// `coupling_n_per_m`: the stiffness with which the teleoperator holds the tool to the handle,
  /// as the hand has learnt it (0: the tool is taken to be where the handle is).
  explicit ScriptRunner(const Script* script = nullptr, double coupling_n_per_m = 0.0)
      : script_(script), coupling_n_per_m_(coupling_n_per_m) {}

  /// Starts the script with the hand where the handle is.
  void Start(const Eigen::Vector3d& handle);
  /// One tick of dt seconds. `felt_up_n` is the force the device pushes up on the hand with.
  HandEvents Advance(const Eigen::Vector3d& handle, double felt_up_n, double contact_force_n,
                     double trace_gain_mps_per_n, double dt);

  const Eigen::Vector3d& desired() const { return x_; }
  bool started() const { return started_; }
  bool done() const { return i_ >= script_->segments.size(); }
  /// Between feeling the surface and starting to lift.
  bool in_contact() const { return in_contact_; }
  const Eigen::Vector3d& contact_location() const { return contact_at_; }
  /// Index of the current touch (palpation or trace), -1 before the first.
  int touch() const { return touch_; }
  /// The current segment's index (segments().size() when done).
  std::size_t segment() const { return i_; }

 private:
  void Enter(std::size_t i);
  void Next() { Enter(i_ + 1); }
  Eigen::Vector3d FreeOffset(const Segment& s, double t) const;
  bool TraceAt(const Segment& s, double travelled, Eigen::Vector2d* xy) const;

  const Script* script_;
  double coupling_n_per_m_ = 0.0;
  double tool_at_contact_ = 0.0;  ///< estimated tool height where contact was felt
  bool started_ = false;
  std::size_t i_ = 0;
  std::uint64_t ticks_ = 0;  ///< in the current segment
  double duration_ = 0.0;    ///< of the current segment (moves derive it from the distance)
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d start_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d anchor_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d contact_at_ = Eigen::Vector3d::Zero();
  bool in_contact_ = false;
  int touch_ = -1;
};

}  // namespace rsoi::scripted_operator
