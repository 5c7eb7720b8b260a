// Fuzz target: an OpenIGTLink message as a client (3D Slicer, or anyone on the lab network)
// sends it to the bridge: the 58-byte header read as Network::OnHeader reads it (byte order, the
// max_body_bytes bound, libOpenIGTLink's MessageHeader::Unpack), then the body through the
// bridge's decoders (plugins/bridge/openigtlink/src/wire.cpp: UnpackTransform, UnpackString,
// libOpenIGTLink's Unpack with the CRC-64 check). Malformed bodies must come back as kBadBody or
// kBadCrc.
#include <cstring>
#include <string>
#include <vector>

#include <igtl_header.h>

#include "fuzz_support.hpp"
#include "wire.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rsoi::igtl_bridge;
  static const Settings settings;
  if (size < IGTL_HEADER_SIZE) return 0;
  igtl_header h;
  std::memcpy(&h, data, sizeof h);
  igtl_header_convert_byte_order(&h);
  if (h.body_size > settings.max_body_bytes || h.body_size > size - IGTL_HEADER_SIZE) return 0;
  const std::string type(h.name, strnlen(h.name, sizeof h.name));
  if (h.version != 1 || (type != "TRANSFORM" && type != "STRING")) return 0;
  auto header = igtl::MessageHeader::New();
  header->InitPack();
  std::memcpy(header->GetPackPointer(), data, IGTL_HEADER_SIZE);
  header->Unpack();
  const std::vector<std::uint8_t> body(data + IGTL_HEADER_SIZE, data + IGTL_HEADER_SIZE + h.body_size);
  if (type == "TRANSFORM") {
    Eigen::Vector3d position;
    Eigen::Quaterniond rotation;
    if (UnpackTransform(settings, header.GetPointer(), body, position, rotation) == Decoded::kOk &&
        (!position.allFinite() || !rotation.coeffs().allFinite())) {
      std::abort();  // a decoded transform is finite and rigid
    }
  } else {
    std::string text;
    (void)UnpackString(header.GetPointer(), body, text);
  }
  return 0;
}
