// The network thread's data path: the tick's slots packed and queued per peer, the peers'
// bytes parsed into messages.
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include <igtl_header.h>

#include "network.hpp"

namespace rsoi::igtl_bridge {
namespace {

std::string Mm(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.2f, %.2f, %.2f) mm RAS", p.x(), p.y(), p.z());
  return buf;
}

// The message types whose bodies the bridge reads; every other body is skipped unread.
bool Kept(const std::string& type) { return type == "TRANSFORM" || type == "STRING" || type.rfind("GET_", 0) == 0; }

}  // namespace

void Network::DrainOutgoing() {
  SendPendingImages();
  // Bounded per pass so that a flood from the tick cannot starve the sockets.
  for (int i = 0; i < 512; ++i) {
    Outgoing* o = out_.Front();
    if (o == nullptr) return;
    Handle(*o);
    o->pixels.reset();  // the image and cloud buffers are released here, not on the tick
    o->cloud.reset();
    out_.Release();
  }
}

void Network::Handle(const Outgoing& o) {
  const std::string& device = s_.devices.at(o.device);
  switch (o.kind) {
    case OutKind::kTransform:
      Broadcast(PackTransform(s_, device, o.stamp, o.position, o.rotation), Type::kTransform, device);
      return;
    case OutKind::kImage: {
      // Packing (a copy and a CRC-64 of the whole image) only pays when some peer can take it;
      // otherwise the newest waits and the one it replaces is a dropped image.
      if (!o.pixels) {
        ++c_.bad_inputs;
        Warn(nullptr, "image:" + device, "image for " + device + " is not rgb8, mono8 or mono16: not sent");
        return;
      }
      Outgoing& pending = pending_images_[o.device];
      if (pending.pixels) c_.image_drops += static_cast<std::uint64_t>(peers());  // no peer had room: each lost it
      pending = o;
      if (ImageRoom()) SendImage(pending);
      return;
    }
    case OutKind::kCloud:
      if (!o.cloud || o.cloud->size() > s_.max_cloud_points) {
        ++c_.oversize_clouds;
        Warn(nullptr, "cloud:" + device,
             "point cloud for " + device + " has " + std::to_string(o.cloud ? o.cloud->size() : 0) +
                 " points, over max_cloud_points (" + std::to_string(s_.max_cloud_points) + "): not sent");
        return;
      }
      if (s_.cloud_as_point) {
        Broadcast(PackCloudAsPoints(s_, device, o.stamp, *o.cloud), Type::kPoint, device);
      } else {
        Broadcast(PackCloud(s_, device, o.stamp, *o.cloud), Type::kPolyData, device);
      }
      return;
    case OutKind::kContact:
      if (s_.contact_as_string) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "contact %u at %s, %.3f N", o.index, Mm(ToRasMm(s_, o.position)).c_str(),
                      o.value);
        Broadcast(PackString(device, o.stamp, buf), Type::kString, device);
      } else {
        Broadcast(PackContactPoint(s_, device, o.stamp, o.position, o.value, o.index), Type::kPoint, device);
      }
      return;
    case OutKind::kPalpation: {
      palpations_.push_back({o.index, o.position, o.value});
      if (s_.estimate_as_string) {
        char buf[200];
        std::snprintf(buf, sizeof buf, "palpation %u: stiffness %.5g %s at %s", o.index, o.value,
                      s_.stiffness_units.c_str(), Mm(ToRasMm(s_, o.position)).c_str());
        Broadcast(PackString(device, o.stamp, buf), Type::kString, device);
        return;
      }
      Broadcast(PackPalpationPoints(s_, device, o.stamp, palpations_), Type::kPoint, device);
      Broadcast(PackPalpationModel(s_, s_.palpation_model_device, o.stamp, palpations_), Type::kPolyData,
                s_.palpation_model_device);
      return;
    }
    case OutKind::kMode: {
      const std::string text(o.text.data());
      Broadcast(PackString(device, o.stamp, text), Type::kString, device);
      Broadcast(PackStatus(device, o.stamp, o.ok, text), Type::kStatus, device);
      return;
    }
  }
}

bool Network::ImageRoom() const {
  for (const auto& p : peers_list_) {
    if (p->fd >= 0 && !p->connecting && p->images < s_.client_image_queue) return true;
  }
  return false;
}

void Network::SendPendingImages() {
  if (!ImageRoom()) return;
  for (auto& [device, pending] : pending_images_) {
    if (pending.pixels) SendImage(pending);
  }
}

void Network::SendImage(Outgoing& o) {
  const std::string& device = s_.devices.at(o.device);
  Packed p = PackImage(s_, device, o);
  o.pixels.reset();
  if (!p) {
    ++c_.bad_inputs;
    Warn(nullptr, "image:" + device,
         "image for " + device + " is inconsistent (size, stride) or not rgb8/mono8/mono16: not sent");
    return;
  }
  Broadcast(p, Type::kImage, device);
}

void Network::Broadcast(const Packed& bytes, Type type, const std::string& device) {
  static constexpr const char* kNames[] = {"TRANSFORM", "IMAGE", "POLYDATA", "POINT", "STRING", "STATUS"};
  const std::string name = kNames[static_cast<int>(type)];
  latest_[{name, device}] = bytes;
  latest_of_type_[name] = bytes;
  for (auto& p : peers_list_) {
    if (p->fd >= 0 && !p->connecting) Enqueue(*p, bytes, type);
  }
}

void Network::Enqueue(Peer& p, const Packed& bytes, Type type) {
  // Drops the oldest entry of a kind, never the one half sent (its tail must follow its head).
  auto drop_oldest = [&](bool image) {
    for (std::size_t i = p.offset > 0 ? 1 : 0; i < p.queue.size(); ++i) {
      if ((p.queue[i].type == Type::kImage) == image) {
        p.queue.erase(p.queue.begin() + static_cast<std::ptrdiff_t>(i));
        return true;
      }
    }
    return false;
  };
  if (type == Type::kImage) {
    if (p.images >= s_.client_image_queue && drop_oldest(true)) {
      --p.images;
      ++c_.image_drops;
    }
    ++p.images;
  } else if (p.queue.size() - p.images >= s_.client_queue) {
    // A peer this far behind loses its oldest images first, then its oldest other messages.
    if (p.images > 0 && drop_oldest(true)) {
      --p.images;
      ++c_.image_drops;
    } else if (drop_oldest(false)) {
      ++c_.message_drops;
    }
  }
  p.queue.push_back({bytes, type});
}

bool Network::Flush(Peer& p) {
  while (!p.queue.empty()) {
    const Pending& front = p.queue.front();
    const std::size_t left = front.bytes->size() - p.offset;
    const ssize_t n = send(p.fd, front.bytes->data() + p.offset, left, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return true;
      Close(p, std::string("lost (") + std::strerror(errno) + ")", false);
      return false;
    }
    c_.bytes_sent += static_cast<std::uint64_t>(n);
    p.offset += static_cast<std::size_t>(n);
    if (p.offset < front.bytes->size()) return true;
    Count(front.type);
    if (front.type == Type::kImage) --p.images;
    p.queue.pop_front();
    p.offset = 0;
  }
  return true;
}

void Network::Count(Type t) {
  switch (t) {
    case Type::kTransform:
      ++c_.sent_transform;
      break;
    case Type::kImage:
      ++c_.sent_image;
      break;
    case Type::kPolyData:
      ++c_.sent_polydata;
      break;
    case Type::kPoint:
      ++c_.sent_point;
      break;
    case Type::kString:
      ++c_.sent_string;
      break;
    case Type::kStatus:
      ++c_.sent_status;
      break;
  }
}

bool Network::Receive(Peer& p) {
  std::uint8_t buf[65536];
  for (int round = 0; round < 16; ++round) {
    const ssize_t n = recv(p.fd, buf, sizeof buf, 0);
    if (n == 0) {
      if (p.header_got > 0 || p.in_body) {
        ++c_.truncated;
        Close(p,
              "closed the connection in the middle of a message (" + std::string(p.in_body ? "body" : "header") +
                  " truncated): dropped",
              true);
      } else {
        Close(p, "disconnected", false);
      }
      return false;
    }
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return true;
      Close(p, std::string("lost (") + std::strerror(errno) + ")", false);
      return false;
    }
    if (!Consume(p, buf, static_cast<std::size_t>(n))) return false;
  }
  return true;
}

bool Network::Consume(Peer& p, const std::uint8_t* data, std::size_t n) {
  while (n > 0) {
    if (!p.in_body) {
      const std::size_t take = std::min(n, p.header.size() - p.header_got);
      std::memcpy(p.header.data() + p.header_got, data, take);
      p.header_got += take;
      data += take;
      n -= take;
      if (p.header_got < p.header.size()) return true;
      if (!OnHeader(p)) return false;
      if (p.body_size == 0) OnMessage(p);
      continue;
    }
    const std::size_t take = static_cast<std::size_t>(std::min<std::uint64_t>(n, p.body_size - p.body_got));
    if (p.keep_body) p.body.insert(p.body.end(), data, data + take);  // grows with what arrived
    p.body_got += take;
    data += take;
    n -= take;
    if (p.body_got == p.body_size) OnMessage(p);
  }
  return true;
}

bool Network::OnHeader(Peer& p) {
  igtl_header h;
  static_assert(sizeof h == IGTL_HEADER_SIZE);
  std::memcpy(&h, p.header.data(), sizeof h);
  igtl_header_convert_byte_order(&h);
  std::string type(h.name, strnlen(h.name, sizeof h.name));
  if (h.body_size > s_.max_body_bytes) {
    ++c_.oversize;
    Close(p,
          "sent a " + type + " header announcing " + std::to_string(static_cast<std::uint64_t>(h.body_size)) +
              " body bytes, over max_body_bytes (" + std::to_string(s_.max_body_bytes) +
              "): disconnected (the stream cannot be resynchronised)",
          true);
    return false;
  }
  p.parsed = igtl::MessageHeader::New();
  p.parsed->InitPack();
  std::memcpy(p.parsed->GetPackPointer(), p.header.data(), p.header.size());
  p.parsed->Unpack();
  p.in_body = true;
  p.body_size = h.body_size;
  p.body_got = 0;
  p.body.clear();
  p.keep_body = h.version == 1 && Kept(type);
  if (!p.keep_body) {
    ++c_.unknown_type;
    Warn(&p, "type:" + type,
         h.version != 1 ? "sent a header of version " + std::to_string(h.version) +
                              " (libOpenIGTLink 1.11 reads version 1; set the peer to protocol 2): skipped"
                        : "sent a message of type \"" + type + "\" that the bridge does not read: skipped");
  }
  return true;
}

void Network::OnMessage(Peer& p) {
  p.in_body = false;
  p.header_got = 0;
  if (!p.keep_body) return;
  const std::string type = p.parsed->GetDeviceType();
  const std::string device = p.parsed->GetDeviceName();
  if (type.rfind("GET_", 0) == 0) {
    ++c_.queries;
    Answer(p, type.substr(4), device);
    return;
  }
  Decoded d = Decoded::kBadBody;
  Incoming in;
  std::string text;
  if (type == "TRANSFORM") {
    d = UnpackTransform(s_, p.parsed, p.body, in.position, in.rotation);
  } else {
    d = UnpackString(p.parsed, p.body, text);
  }
  p.body.clear();
  p.body.shrink_to_fit();
  if (d == Decoded::kBadCrc) {
    ++c_.bad_crc;
    Warn(&p, "crc", "sent a " + type + " (" + device + ") whose CRC-64 does not match its body: dropped");
    return;
  }
  if (d == Decoded::kBadBody) {
    ++c_.bad_body;
    Warn(&p, "body:" + type, "sent a malformed or non-rigid " + type + " (" + device + "): dropped");
    return;
  }
  std::strncpy(in.device.data(), device.c_str(), in.device.size() - 1);
  if (type == "TRANSFORM") {
    ++c_.received_transform;
    in.kind = InKind::kTransform;
    int port = -1;
    for (int i = 0; i < 2; ++i) {
      if (s_.receive_devices[i] == device) port = i;
    }
    if (port < 0) {
      for (int i = 0; i < 2; ++i) {
        if (port < 0 && s_.receive_devices[i] == "*") port = i;
      }
    }
    if (port < 0) {
      Warn(&p, "device:" + device, "sent TRANSFORM \"" + device + "\", which no receive port takes: dropped");
      return;
    }
    in.port = static_cast<std::uint8_t>(port);
  } else {
    ++c_.received_string;
    const auto it = s_.mode_commands.find(text);
    if ((!s_.command_device.empty() && device != s_.command_device) || it == s_.mode_commands.end()) {
      ++c_.unmapped_strings;
      Warn(&p, "string",
           "sent STRING \"" + text.substr(0, 60) + "\" (" + device + "), which names no mode_commands entry: ignored");
      return;
    }
    in.kind = InKind::kModeCommand;
    std::strncpy(in.mode.data(), it->second.c_str(), in.mode.size() - 1);
  }
  Incoming* slot = in_.Claim();
  if (slot == nullptr) {
    ++c_.incoming_drops;
    return;
  }
  *slot = in;
  in_.Publish();
}

// GET_<TYPE> (OpenIGTLink 2 queries): the newest message of that device, or of that type when the
// device is not one of ours. Before any message of that type was sent there is no answer: the
// first one reaches every peer anyway (an early STATUS would only confuse a peer that waits for
// the data, as the reference PolyDataClient does).
void Network::Answer(Peer& p, const std::string& type, const std::string& device) {
  auto it = latest_.find({type, device});
  Packed bytes = it != latest_.end() ? it->second : nullptr;
  if (!bytes) {
    auto t = latest_of_type_.find(type);
    if (t != latest_of_type_.end()) bytes = t->second;
  }
  if (!bytes) return;
  Enqueue(p, bytes,
          type == "TRANSFORM"  ? Type::kTransform
          : type == "IMAGE"    ? Type::kImage
          : type == "POLYDATA" ? Type::kPolyData
          : type == "POINT"    ? Type::kPoint
          : type == "STRING"   ? Type::kString
                               : Type::kStatus);
}

}  // namespace rsoi::igtl_bridge
