// Writes the binary seed inputs of tests/fuzz/corpus/ (run by hand, `build/fuzz/fuzz_make_seeds
// tests/fuzz/corpus`, when a wire format changes; the output is checked in): for every ROS 2
// mapping and part, and for every DDS wire type in both XCDR versions, a sample encoded by the
// runtime's own encoders; OpenIGTLink TRANSFORM and STRING messages packed by the bridge's
// wire.cpp. Values are small but not empty (an image of 4 x 2 pixels, a cloud of 3 points), so
// that the fuzzer starts from every branch of the decoders.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include "rsoi/mcap/mcap.hpp"
#include "rsoi/msg/all.hpp"
#include "rsoi/msg/inspect.hpp"
#include "rsoi/ros2/mapping.hpp"
#include "transport/dds/wire_types.hpp"
#include "wire.hpp"

namespace {

namespace fs = std::filesystem;
using rsoi::TypeOps;

void Save(const fs::path& file, const std::uint8_t* prefix, std::size_t np, const std::uint8_t* data, std::size_t n) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(prefix), static_cast<std::streamsize>(np));
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n));
  std::printf("%s (%zu bytes)\n", file.string().c_str(), np + n);
}

std::string Slug(std::string_view name) {
  std::string s(name);
  for (char& c : s) {
    if (c == '.' || c == '/') c = '_';
  }
  return s;
}

/// A value of `type` with something in it: the few types with buffers get small, consistent ones.
std::unique_ptr<void, void (*)(void*) noexcept> Sample(const TypeOps& type) {
  std::unique_ptr<void, void (*)(void*) noexcept> v(type.create(), type.destroy);
  namespace msg = rsoi::msg;
  const std::string_view name = type.name;
  auto image = [](msg::Image& im) {
    im.header.frame_id = "camera";
    im.width = 4;
    im.height = 2;
    im.stride = 12;
    im.encoding = "rgb8";
    im.data = std::make_shared<const std::vector<std::uint8_t>>(24, std::uint8_t{7});
  };
  if (name == msg::Image::kTypeName) image(*static_cast<msg::Image*>(v.get()));
  if (name == msg::StereoImage::kTypeName) {
    image(static_cast<msg::StereoImage*>(v.get())->left);
    image(static_cast<msg::StereoImage*>(v.get())->right);
  }
  if (name == msg::PointCloud::kTypeName) {
    auto d = std::make_shared<msg::PointCloudData>();
    for (int i = 0; i < 3; ++i) {
      d->xyz.emplace_back(0.01f * static_cast<float>(i), 0.02f, 0.1f);
      d->normals.emplace_back(0.0f, 0.0f, 1.0f);
      d->rgb.push_back({200, 100, 50});
      d->row.push_back(i);
      d->col.push_back(2 * i);
    }
    static_cast<msg::PointCloud*>(v.get())->data = d;
  }
  if (name == msg::JointState::kTypeName) {
    auto& j = *static_cast<msg::JointState*>(v.get());
    j.name = {"outer_yaw", "outer_pitch"};
    j.position = {0.1, 0.2};
    j.velocity = {0.0, 0.0};
    j.effort = {1.0, 2.0};
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR (tests/fuzz/corpus)\n", argv[0]);
    return 2;
  }
  const fs::path root = argv[1];
  // ROS 2: [mapping index, part, CDR with its encapsulation header].
  const auto mappings = rsoi::ros2::Mappings();
  for (std::size_t i = 0; i < mappings.size(); ++i) {
    const auto& m = mappings[i];
    const TypeOps* type = rsoi::msg::StandardTypeOps(std::string(m.rsoi_type) + "/" + std::to_string(m.rsoi_version));
    const auto value = Sample(*type);
    for (std::size_t p = 0; p < m.parts.size(); ++p) {
      std::vector<std::uint8_t> bytes;
      rsoi::ros2::CdrWriter w(bytes);
      m.encode(value.get(), p, 0, w);
      const std::uint8_t prefix[2] = {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(p)};
      Save(root / "ros2_cdr" / (Slug(m.rsoi_type) + "_" + Slug(m.parts[p].type) + "_" + std::to_string(p)), prefix, 2,
           bytes.data(), bytes.size());
    }
  }
  // DDS: [wire type index, flags (bit 1: XCDR2), the CDR body Cyclone's writer makes].
  const auto& types = rsoi::framework::dds::WireTypes();
  for (std::size_t i = 0; i < types.size(); ++i) {
    const auto& t = types[i];
    const auto value = Sample(*t.ops);
    std::vector<std::uint64_t> wire((t.descriptor->m_size + 7) / 8, 0);
    rsoi::framework::dds::WriteScratch scratch;
    t.ToWire(value.get(), wire.data(), scratch);
    for (std::uint32_t xcdr : {1u, 2u}) {
      dds_ostream_t os;
      dds_ostream_init(&os, 0, xcdr);
      dds_stream_write(&os, reinterpret_cast<const char*>(wire.data()), t.descriptor->m_ops);
      const std::uint8_t prefix[2] = {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(xcdr == 2 ? 2 : 0)};
      Save(root / "dds_wire" / (Slug(t.name) + "_xcdr" + std::to_string(xcdr)), prefix, 2, os.m_buffer, os.m_index);
      dds_ostream_fini(&os);
    }
  }
  // The live view's client messages: [kind, length (2 bytes LE), message] records.
  {
    std::vector<std::uint8_t> session;
    auto record = [&](std::uint8_t kind, const std::vector<std::uint8_t>& m) {
      session.push_back(kind);
      session.push_back(static_cast<std::uint8_t>(m.size() & 0xff));
      session.push_back(static_cast<std::uint8_t>(m.size() >> 8));
      session.insert(session.end(), m.begin(), m.end());
    };
    auto text = [&](std::string_view t) { record(0, std::vector<std::uint8_t>(t.begin(), t.end())); };
    auto publish = [&](std::uint8_t channel, const std::vector<std::uint8_t>& payload) {
      std::vector<std::uint8_t> m = {0x01, channel, 0, 0, 0};
      m.insert(m.end(), payload.begin(), payload.end());
      record(1, m);
    };
    auto cdr_of = [&](std::string_view ros_type) {
      const rsoi::ros2::Mapping* m = rsoi::ros2::FindMappingByRosType(ros_type);
      const TypeOps* type =
          rsoi::msg::StandardTypeOps(std::string(m->rsoi_type) + "/" + std::to_string(m->rsoi_version));
      const auto value = Sample(*type);
      std::vector<std::uint8_t> bytes;
      rsoi::ros2::CdrWriter w(bytes);
      m->encode(value.get(), 0, 0, w);
      return bytes;
    };
    text(R"({"op":"advertise","channels":[)"
         R"({"id":1,"topic":"/robot/target","encoding":"cdr","schemaName":"geometry_msgs/msg/PoseStamped"},)"
         R"({"id":2,"topic":"/runtime/mode_command","encoding":"json"},)"
         R"({"id":3,"topic":"/camera/image","encoding":"cdr","schemaName":"sensor_msgs/msg/Image"}]})");
    publish(1, cdr_of("geometry_msgs/msg/PoseStamped"));
    publish(3, cdr_of("sensor_msgs/msg/Image"));
    const std::string mode = R"({"mode":"scan"})";
    publish(2, std::vector<std::uint8_t>(mode.begin(), mode.end()));
    text(R"({"op":"subscribe","subscriptions":[{"id":7,"channelId":0},{"id":8,"channelId":3}]})");
    text(R"({"op":"unsubscribe","subscriptionIds":[7]})");
    text(R"({"op":"unadvertise","channelIds":[1,2]})");
    text(R"({"op":"getParameters"})");
    Save(root / "live_view_client" / "session", nullptr, 0, session.data(), session.size());
  }
  // MCAP: a few messages on two channels, once per compression, chunks small enough to be several.
  for (const auto compression :
       {rsoi::mcap::Compression::kNone, rsoi::mcap::Compression::kLz4, rsoi::mcap::Compression::kZstd}) {
    const fs::path file = root / "mcap" / ("small_" + std::string(rsoi::mcap::ToString(compression)) + ".mcap");
    fs::create_directories(file.parent_path());
    rsoi::mcap::Writer w;
    rsoi::mcap::WriterOptions o;
    o.compression = compression;
    o.chunk_size = 96;
    w.Open(file.string(), o);
    const auto schema = w.AddSchema("geometry_msgs/msg/Vector3Stamped", "ros2msg", "float64 x\nfloat64 y\nfloat64 z\n");
    const auto a = w.AddChannel(schema, "/a", "cdr", {{"rsoi_type", "rsoi.msg.Vector3/1"}});
    const auto b = w.AddChannel(0, "/b", "json");
    for (std::uint32_t i = 0; i < 4; ++i) {
      const std::vector<std::uint8_t> cdr(28, static_cast<std::uint8_t>(i));
      w.Write(a, i, 1000 * i, 1000 * i, cdr.data(), cdr.size());
      const std::string json = "{\"i\":" + std::to_string(i) + "}";
      w.Write(b, i, 1000 * i + 500, 1000 * i + 500, reinterpret_cast<const std::uint8_t*>(json.data()), json.size());
    }
    w.AddMetadata("rsoi", {{"clock", "sim"}});
    w.Close();
    std::printf("%s\n", file.string().c_str());
  }
  // OpenIGTLink: whole messages (header + body) as the bridge packs them.
  namespace igtl_bridge = rsoi::igtl_bridge;
  const igtl_bridge::Settings s;
  const auto transform =
      igtl_bridge::PackTransform(s, "Target", 123456789, Eigen::Vector3d(0.01, 0.02, 0.03),
                                 Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())));
  Save(root / "openigtlink" / "transform", nullptr, 0, transform->data(), transform->size());
  const auto text = igtl_bridge::PackString("Command", 42, "mode scan");
  Save(root / "openigtlink" / "string", nullptr, 0, text->data(), text->size());
  return 0;
}
