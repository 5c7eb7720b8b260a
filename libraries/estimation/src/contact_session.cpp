#include "rsoi/estimation/contact_session.hpp"

#include <stdexcept>

namespace rsoi::estimation {

void ContactSession::Configure(const AxisConfig& config) {
  if (!(config.push_direction.norm() > 1e-9)) throw std::invalid_argument("expected a non-zero push direction");
  config_ = config;
  config_.push_direction.normalize();
  Reset();
}

void ContactSession::Reset() {
  in_contact_ = false;
  direction_ = config_.push_direction;
  force_sum_.setZero();
  sample_ = {};
}

SessionEvent ContactSession::Update(bool contact, const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                    const Eigen::Vector3d& force) {
  SessionEvent event = SessionEvent::kNone;
  if (contact && !in_contact_) {
    location_ = p;
    const double magnitude = force.norm();
    direction_ = config_.from_force_at_contact && magnitude >= config_.min_force_n ? Eigen::Vector3d(-force / magnitude)
                                                                                   : config_.push_direction;
    in_contact_ = true;
    force_sum_.setZero();
    event = SessionEvent::kOnset;
  } else if (!contact && in_contact_) {
    return Release();
  }
  if (!in_contact_) return event;
  if (config_.follow_force) {
    force_sum_ += force;
    const double magnitude = force_sum_.norm();
    if (magnitude >= config_.min_force_n) direction_ = -force_sum_ / magnitude;
  }
  sample_.x = (p - location_).dot(direction_);
  sample_.xdot = v.dot(direction_);
  sample_.f = -force.dot(direction_);
  if (event == SessionEvent::kOnset) {
    sample_.f_onset = sample_.f;
    sample_.xdot_onset = sample_.xdot;
  }
  return event;
}

SessionEvent ContactSession::Release() {
  if (!in_contact_) return SessionEvent::kNone;
  in_contact_ = false;
  return SessionEvent::kRelease;
}

}  // namespace rsoi::estimation
