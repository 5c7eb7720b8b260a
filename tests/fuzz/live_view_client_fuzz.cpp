// Fuzz target: what a Foxglove WebSocket client sends the live view (`rsoi run --serve`), after
// Beast's framing: a sequence of text messages (the protocol's JSON: subscribe, unsubscribe,
// advertise, unadvertise) and binary ones (clientPublish: a ModeCommand as JSON, or CDR for a
// remote input, decoded and checked as the live view does) through one ClientProtocol, so that a
// publish may follow its advertise. Input: records of [kind: 0 text, 1 binary][length: 2 bytes,
// little-endian][message]. The view behind it has 4 channels and two remote inputs, a
// PoseStamped and an Image.
#include <cstdlib>
#include <memory>

#include "fuzz_support.hpp"
#include "rsoi/msg/inspect.hpp"
#include "serve/client_protocol.hpp"

namespace {

using rsoi::framework::live::ClientHost;

using Value = std::unique_ptr<void, void (*)(void*) noexcept>;

struct Remote {
  const rsoi::ros2::Mapping* mapping = nullptr;
  const rsoi::TypeOps* type = nullptr;
  Value value{nullptr, nullptr};
};

struct View {
  ClientHost host;
  std::vector<Remote> remote;
  std::uint64_t modes = 0;
  View() {
    host.channels = 4;
    host.remote = {{"/robot/target", "robot.target", "geometry_msgs/msg/PoseStamped"},
                   {"/camera/image", "camera.image", "sensor_msgs/msg/Image"}};
    for (const auto& r : host.remote) {
      Remote x;
      x.mapping = rsoi::ros2::FindMappingByRosType(r.ros_type);
      if (x.mapping == nullptr) std::abort();
      x.type =
          rsoi::msg::StandardTypeOps(std::string(x.mapping->rsoi_type) + "/" + std::to_string(x.mapping->rsoi_version));
      x.value = Value(x.type->create(), x.type->destroy);
      remote.push_back(std::move(x));
    }
    host.update_wanted = [] {};
    host.deliver = [this](std::size_t i, std::string_view payload) {
      Remote& r = remote.at(i);
      return rsoi::framework::live::DecodeClientSample(*r.mapping, *r.type, r.value.get(), payload,
                                                       host.remote[i].topic, host.remote[i].ros_type);
    };
    host.submit_mode = [this](const std::string&) { return ++modes; };
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static View view;
  std::size_t answers = 0;
  rsoi::framework::live::ClientProtocol client(view.host, [&](int level, const std::string& message) {
    if (level < 0 || level > 2 || message.empty()) std::abort();  // every answer is a status with a message
    ++answers;
  });
  while (size >= 3) {
    const bool binary = (data[0] & 1) != 0;
    const std::size_t n = std::min<std::size_t>(data[1] | (std::size_t{data[2]} << 8), size - 3);
    const std::string_view message(reinterpret_cast<const char*>(data + 3), n);
    if (binary) {
      client.OnBinary(message);
    } else {
      client.OnText(message);
    }
    if (client.subscriptions().size() > rsoi::framework::live::kMaxClientSubscriptions) std::abort();
    data += 3 + n;
    size -= 3 + n;
  }
  return 0;
}
