#pragma once
/// @file
/// What a sample received from another process must satisfy before an instance sees it, beyond
/// what its wire format guarantees: images within kMaxImageDimension whose pixel buffer matches
/// height x stride and whose stride holds a row of the encoding; clouds within kMaxCloudPoints
/// whose optional per-point arrays are empty or one entry a point; and no NaN or infinite
/// floating-point field anywhere (rsoi/msg/inspect.hpp). Called by the DDS and ROS 2
/// readers and the live view's remote inputs after decoding.

#include <string>

#include "rsoi/type.hpp"

namespace rsoi::framework {

/// "" when the value of `type` may be delivered; otherwise why not ("image width 20000 is over
/// the limit of 16384 pixels (kMaxImageDimension in framework/common/limits.hpp ...)").
std::string ReceivedSampleProblem(const TypeOps& type, const void* value);

}  // namespace rsoi::framework
