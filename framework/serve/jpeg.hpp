#pragma once
/// @file
/// JPEG encoding of an RSOI image for the live view's image streams (OpenCV's imgcodecs).

#include <string>

#include "rsoi/msg/vision.hpp"

namespace rsoi::framework {

/// Encodes rgb8, bgr8, rgba8, bgra8, mono8, mono16 (scaled to 8 bits) and 32FC1 (min..max to
/// 0..255) images; false for another encoding or an inconsistent size.
bool EncodeJpeg(const msg::Image& image, int quality, std::string& out);

}  // namespace rsoi::framework
