#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "rsoi/msg/header.hpp"

namespace rsoi::msg {

/// A 3-vector in header.frame_id (position m, velocity m/s, force N — the port says which).
struct Vector3 {
  RSOI_MESSAGE_TYPE("rsoi.msg.Vector3", 1);
  Header header;
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  RSOI_FIELDS(Vector3, header, value);
};

/// Position (m) and orientation of a frame, expressed in header.frame_id.
struct Pose {
  RSOI_MESSAGE_TYPE("rsoi.msg.Pose", 1);
  Header header;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  RSOI_FIELDS(Pose, header, position, orientation);
};

/// Linear (m/s) and angular (rad/s) velocity.
struct Twist {
  RSOI_MESSAGE_TYPE("rsoi.msg.Twist", 1);
  Header header;
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();
  RSOI_FIELDS(Twist, header, linear, angular);
};

/// Force (N) and torque (N m).
struct Wrench {
  RSOI_MESSAGE_TYPE("rsoi.msg.Wrench", 1);
  Header header;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  RSOI_FIELDS(Wrench, header, force, torque);
};

/// The pose of child_frame_id in header.frame_id (the parent): p_parent = R p_child + t.
struct Transform {
  RSOI_MESSAGE_TYPE("rsoi.msg.Transform", 1);
  Header header;
  std::string child_frame_id;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  RSOI_FIELDS(Transform, header, child_frame_id, translation, rotation);

  Eigen::Isometry3d ToIsometry() const {
    Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
    iso.linear() = rotation.toRotationMatrix();
    iso.translation() = translation;
    return iso;
  }
};

}  // namespace rsoi::msg
