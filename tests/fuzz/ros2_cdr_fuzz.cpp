// Fuzz target: ROS 2 CDR as a ROS 2 peer (framework/transport/ros2) or a live-view client
// publishing to a remote input (framework/serve) sends it, through the one ROS 2 mapping's
// decoder, then the non-finite check both apply before a value reaches an instance. The first
// byte picks the mapping, the second the part; the rest is the sample (encapsulation header
// included). Bad CDR must throw rsoi::ros2::CdrError; any other exception escapes.
#include <memory>

#include "fuzz_support.hpp"
#include "rsoi/msg/inspect.hpp"
#include "rsoi/ros2/mapping.hpp"
#include "rsoi/type.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const auto mappings = rsoi::ros2::Mappings();
  const rsoi::ros2::Mapping& m = mappings[data[0] % mappings.size()];
  const std::size_t part = data[1] % m.parts.size();
  const rsoi::TypeOps* type =
      rsoi::msg::StandardTypeOps(std::string(m.rsoi_type) + "/" + std::to_string(m.rsoi_version));
  if (type == nullptr) std::abort();  // every mapped type is a standard message
  const std::unique_ptr<void, void (*)(void*) noexcept> value(type->create(), type->destroy);
  try {
    rsoi::ros2::CdrReader reader(data + 2, size - 2);
    m.decode(reader, part, 0, value.get());
  } catch (const rsoi::ros2::CdrError&) {
    return 0;
  }
  (void)rsoi::msg::FirstNonFinite(*type, value.get());
  return 0;
}
