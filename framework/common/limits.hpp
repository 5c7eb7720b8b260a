#pragma once
/// @file
/// The sizes RSOI accepts where data enters, by design rather than by luck (README "Limits"):
/// each check refuses with a message naming the limit, its value and this file. They are named
/// constants, not manifest settings: the manifest limits guard the parsing of the manifest itself
/// (a document cannot raise the bound that is checked before it is read), and the received-sample
/// limits guard against a peer on the network, which a deployment's own file should not be able
/// to switch off by accident. To raise one, change it here and rebuild.

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace rsoi::framework {

/// Where every message says the limits live.
inline constexpr std::string_view kLimitsFile = "framework/common/limits.hpp";

// ---- JSON documents (manifests, plugin.json, configs read by the runtime) ---------------------
/// Bytes of one manifest or plugin.json file (the largest manifest of the tree is about 10 KiB).
inline constexpr std::size_t kMaxJsonDocumentBytes = 4u << 20;
/// Nesting depth of arrays and objects (nlohmann's parser recurses once a level).
inline constexpr std::size_t kMaxJsonDepth = 64;
/// Bytes of one string or object key.
inline constexpr std::size_t kMaxJsonStringBytes = 64u << 10;
/// Instances in one manifest.
inline constexpr std::size_t kMaxInstances = 4096;

// ---- samples received from another process (DDS, ROS 2, live-view clients) ------------------
/// Width and height of a received image, in pixels.
inline constexpr std::uint32_t kMaxImageDimension = 16384;
/// Points of a received point cloud.
inline constexpr std::size_t kMaxCloudPoints = 10'000'000;

}  // namespace rsoi::framework
