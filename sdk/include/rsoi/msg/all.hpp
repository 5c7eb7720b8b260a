#pragma once
/// @file All standard message types, and the one list of them (StandardTypeList) every registry
/// derives from: the SDK's StandardTypes(), the conformance samples, the DDS wire types.
#include "rsoi/msg/geometry.hpp"
#include "rsoi/msg/header.hpp"
#include "rsoi/msg/mode.hpp"
#include "rsoi/msg/robot.hpp"
#include "rsoi/msg/tissue.hpp"
#include "rsoi/msg/vision.hpp"

namespace rsoi::msg {

template <class... T>
struct TypeList {};

/// Every standard message type. A new one is added here, beside its struct and field list.
using StandardTypeList =
    TypeList<Vector3, Pose, Twist, Wrench, Transform, JointState, OperatingState, StateCommand, ContactEvent,
             TissueEstimate, PointCloud, Image, StereoImage, CameraInfo, Polygon2D, ModeCommand, ModeAck, Float64Array>;

}  // namespace rsoi::msg
