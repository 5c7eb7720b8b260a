// bridge/openigtlink: RSOI ports to and from OpenIGTLink peers (3D Slicer's OpenIGTLinkIF).
//
// The tick only reads its inputs into preallocated slots of a lock-free ring (shared image and
// cloud buffers by reference) and publishes what the network thread decoded into the other ring:
// it never blocks, locks, allocates or touches a socket. Everything else (packing with
// libOpenIGTLink, per-peer bounded queues, parsing and checking what peers send) runs on the
// network thread (network.cpp).
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "bridge.hpp"

namespace rsoi::igtl_bridge {

StepResult OpenIgtLinkBridge::OnStep() {
  if (network_->failed()) throw std::runtime_error(network_->failure());
  SendPoses();
  for (int i = 0; i < 2; ++i) {
    if (image_[i]->Read() != ReadStatus::kNew) continue;
    const msg::Image& im = image_[i]->value();
    const bool rgb8 = im.encoding == "rgb8", mono8 = im.encoding == "mono8", mono16 = im.encoding == "mono16";
    Outgoing* o = Slot(OutKind::kImage, i == 0 ? kImage : kImage2, im.header.stamp_ns);
    if (o == nullptr) continue;
    o->pixels = rgb8 || mono8 || mono16 ? im.data : nullptr;  // another encoding arrives empty: warned there
    o->width = im.width;
    o->height = im.height;
    o->stride = im.stride;
    o->encoding = mono16 ? Encoding::kMono16 : mono8 ? Encoding::kMono8 : Encoding::kRgb8;
    out_.Publish();
  }
  if (cloud_.Read() == ReadStatus::kNew) {
    if (Outgoing* o = Slot(OutKind::kCloud, kCloud, cloud_.value().header.stamp_ns)) {
      o->cloud = cloud_.value().data;
      out_.Publish();
    }
  }
  while (contact_.Read() == ReadStatus::kNew) {
    const msg::ContactEvent& c = contact_.value();
    if (c.in_contact && !in_contact_ && c.location.allFinite()) {
      if (Outgoing* o = Slot(OutKind::kContact, kContact, c.header.stamp_ns)) {
        o->position = c.location;
        o->value = c.normal_force;
        o->index = ++contacts_;
        out_.Publish();
      }
    }
    in_contact_ = c.in_contact;
  }
  SendEstimates();
  while (mode_ack_.Read() == ReadStatus::kNew) {
    const msg::ModeAck& a = mode_ack_.value();
    if (Outgoing* o = Slot(OutKind::kMode, kMode, a.header.stamp_ns)) {
      o->ok = a.success;
      std::snprintf(o->text.data(), o->text.size(), "mode %s (from %s, request %llu): %s%s", a.mode.c_str(),
                    a.previous_mode.c_str(), static_cast<unsigned long long>(a.request_id),
                    a.success ? "ok" : "failed: ", a.success ? "" : a.message.c_str());
      out_.Publish();
    }
  }
  network_->Wake();
  PublishIncoming();
  return StepResult::kOk;
}

void OpenIgtLinkBridge::SendPoses() {
  for (int i = 0; i < 2; ++i) {
    if (pose_[i]->Read() == ReadStatus::kNew) {
      const msg::Pose& p = pose_[i]->value();
      if (p.position.allFinite() && p.orientation.coeffs().allFinite() && p.orientation.norm() > 0) {
        if (Outgoing* o = Slot(OutKind::kTransform, i == 0 ? kPose : kPose2, p.header.stamp_ns)) {
          o->position = p.position;
          o->rotation = p.orientation;
          out_.Publish();
        }
      }
    }
    if (transform_[i]->Read() == ReadStatus::kNew) {
      const msg::Transform& t = transform_[i]->value();
      if (t.translation.allFinite() && t.rotation.coeffs().allFinite() && t.rotation.norm() > 0) {
        if (Outgoing* o = Slot(OutKind::kTransform, i == 0 ? kTransform : kTransform2, t.header.stamp_ns)) {
          o->position = t.translation;
          o->rotation = t.rotation;
          out_.Publish();
        }
      }
    }
  }
}

// A palpation opens when in_contact rises (at contact_location, fixed by the estimator at onset)
// and is sent when it falls, with the last finite estimate: the value the stiffness map paints.
void OpenIgtLinkBridge::SendEstimates() {
  while (estimate_.Read() == ReadStatus::kNew) {
    const msg::TissueEstimate& e = estimate_.value();
    if (e.in_contact && !palpating_) {
      palpating_ = e.contact_location.allFinite();
      palpation_at_ = e.contact_location;
      have_k_ = false;
    }
    if (palpating_ && e.in_contact) {
      const double k = use_stiffness_index_ ? e.stiffness_index : e.stiffness;
      if (std::isfinite(k)) {
        k_ = k;
        have_k_ = true;
      }
    }
    if (palpating_ && !e.in_contact) {
      palpating_ = false;
      if (!have_k_) continue;
      if (Outgoing* o = Slot(OutKind::kPalpation, kEstimate, e.header.stamp_ns)) {
        o->position = palpation_at_;
        o->value = k_;
        o->index = ++palpations_;
        out_.Publish();
      }
    }
  }
}

void OpenIgtLinkBridge::PublishIncoming() {
  Incoming* in = in_.Front();
  if (in == nullptr && await_input_s_ > 0) {
    // Lockstep (await_input_s > 0, for sim-clock runs against a peer): wait for the peer's next message.
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(await_input_s_);
    while ((in = in_.Front()) == nullptr && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
  }
  for (int i = 0; i < 64 && in != nullptr; ++i, in = in_.Front()) {
    if (in->kind == InKind::kTransform) {
      received_value_.header.stamp_ns = Now();
      ++received_value_.header.seq;
      received_value_.child_frame_id.assign(in->device.data());
      received_value_.translation = in->position;
      received_value_.rotation = in->rotation;
      received_[in->port]->Write(received_value_);
    } else {
      command_value_.header.stamp_ns = Now();
      ++command_value_.header.seq;
      command_value_.mode.assign(in->mode.data());
      command_value_.request_id = next_request_id_++;
      mode_command_.Write(command_value_);
    }
    in_.Release();
  }
}

}  // namespace rsoi::igtl_bridge

RSOI_PLUGIN(rsoi::igtl_bridge::OpenIgtLinkBridge, "openigtlink", "1.0.0")
