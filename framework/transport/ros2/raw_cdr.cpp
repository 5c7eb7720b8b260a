// The raw-CDR sertype and serdata (raw_cdr.hpp). Modelled on what rmw_cyclonedds' serdata.cpp
// does for Cyclone 0.10: a serdata is a byte buffer; keys do not exist.
#include "transport/ros2/raw_cdr.hpp"

#include <cstring>
#include <new>

#include <dds/ddsi/q_radmin.h>

namespace rsoi::framework::ros2dds {

namespace {

struct RawSertype : ddsi_sertype {};

RawSerdata* New(const ddsi_sertype* type, ddsi_serdata_kind kind) {
  auto* d = new (std::nothrow) RawSerdata();
  if (d == nullptr) return nullptr;
  ddsi_serdata_init(d, type, kind);
  return d;
}

bool EqKey(const ddsi_serdata*, const ddsi_serdata*) { return true; }

std::uint32_t Size(const ddsi_serdata* d) { return static_cast<std::uint32_t>(Bytes(d).size()); }

void Free(ddsi_serdata* d) { delete static_cast<RawSerdata*>(d); }

ddsi_serdata* FromSer(const ddsi_sertype* type, ddsi_serdata_kind kind, const nn_rdata* frag, std::size_t size) {
  RawSerdata* d = New(type, kind);
  if (d == nullptr) return nullptr;
  try {
    d->buf.assign((size + 3) & ~std::size_t{3}, 0);
  } catch (const std::bad_alloc&) {
    delete d;
    return nullptr;
  }
  // Fragments may overlap; copy each byte range once, in order.
  std::uint32_t off = 0;
  for (; frag != nullptr; frag = frag->nextfrag) {
    if (frag->maxp1 <= off) continue;
    if (frag->min > off || frag->maxp1 > size) break;  // a hole or an overrun: keep what is whole
    const unsigned char* payload = NN_RMSG_PAYLOADOFF(frag->rmsg, NN_RDATA_PAYLOAD_OFF(frag));
    std::memcpy(d->buf.data() + off, payload + (off - frag->min), frag->maxp1 - off);
    off = frag->maxp1;
  }
  d->size = off;
  d->Publish();
  return d;
}

ddsi_serdata* FromSerIov(const ddsi_sertype* type, ddsi_serdata_kind kind, ddsrt_msg_iovlen_t niov,
                         const ddsrt_iovec_t* iov, std::size_t size) {
  RawSerdata* d = New(type, kind);
  if (d == nullptr) return nullptr;
  d->buf.assign((size + 3) & ~std::size_t{3}, 0);
  std::size_t at = 0;
  for (ddsrt_msg_iovlen_t i = 0; i < niov && at < size; ++i) {
    const std::size_t n = std::min<std::size_t>(iov[i].iov_len, size - at);
    std::memcpy(d->buf.data() + at, iov[i].iov_base, n);
    at += n;
  }
  d->size = static_cast<std::uint32_t>(at);
  d->Publish();
  return d;
}

ddsi_serdata* FromKeyhash(const ddsi_sertype* type, const ddsi_keyhash*) { return New(type, SDK_KEY); }

ddsi_serdata* FromSample(const ddsi_sertype* type, ddsi_serdata_kind kind, const void* sample) {
  RawSerdata* d = New(type, kind);
  if (d != nullptr && kind == SDK_DATA) {
    const auto& b = static_cast<const RawSample*>(sample)->bytes;
    d->Assign(b.data(), b.size());
  }
  return d;
}

void ToSer(const ddsi_serdata* d, std::size_t off, std::size_t sz, void* buf) {
  const auto& b = Bytes(d);
  // Cyclone may ask for the padding up to a multiple of 4 beyond size(): zeros.
  const std::size_t have = off < b.size() ? std::min(sz, b.size() - off) : 0;
  if (have > 0) std::memcpy(buf, b.data() + off, have);
  if (have < sz) std::memset(static_cast<char*>(buf) + have, 0, sz - have);
}

ddsi_serdata* ToSerRef(const ddsi_serdata* d, std::size_t off, std::size_t sz, ddsrt_iovec_t* ref) {
  ref->iov_base = const_cast<std::uint8_t*>(Bytes(d).data()) + off;
  ref->iov_len = static_cast<ddsrt_iov_len_t>(sz);
  return ddsi_serdata_ref(d);
}

void ToSerUnref(ddsi_serdata* d, const ddsrt_iovec_t*) { ddsi_serdata_unref(d); }

bool ToSample(const ddsi_serdata* d, void* sample, void**, void*) {
  if (d->kind == SDK_DATA) {
    const auto b = Bytes(d);
    static_cast<RawSample*>(sample)->bytes.assign(b.begin(), b.end());
  }
  return true;
}

ddsi_serdata* ToUntyped(const ddsi_serdata* d) {
  RawSerdata* u = New(d->type, SDK_KEY);
  if (u != nullptr) u->type = nullptr;
  return u;
}

bool UntypedToSample(const ddsi_sertype*, const ddsi_serdata*, void*, void**, void*) { return true; }

std::size_t Print(const ddsi_sertype*, const ddsi_serdata* d, char* buf, std::size_t size) {
  return static_cast<std::size_t>(std::snprintf(buf, size, "(%zu bytes of CDR)", Bytes(d).size()));
}

void GetKeyhash(const ddsi_serdata*, ddsi_keyhash* buf, bool) { std::memset(buf, 0, sizeof(*buf)); }

const ddsi_serdata_ops kSerdataOps = {
    .eqkey = EqKey,
    .get_size = Size,
    .from_ser = FromSer,
    .from_ser_iov = FromSerIov,
    .from_keyhash = FromKeyhash,
    .from_sample = FromSample,
    .to_ser = ToSer,
    .to_ser_ref = ToSerRef,
    .to_ser_unref = ToSerUnref,
    .to_sample = ToSample,
    .to_untyped = ToUntyped,
    .untyped_to_sample = UntypedToSample,
    .free = Free,
    .print = Print,
    .get_keyhash = GetKeyhash,
#ifdef DDS_HAS_SHM
    .get_sample_size = nullptr,
    .from_iox_buffer = nullptr,
#endif
};

void FreeType(ddsi_sertype* t) {
  ddsi_sertype_fini(t);
  delete static_cast<RawSertype*>(t);
}

void ZeroSamples(const ddsi_sertype*, void* samples, std::size_t count) {
  auto* s = static_cast<RawSample*>(samples);
  for (std::size_t i = 0; i < count; ++i) s[i].bytes.clear();
}

void ReallocSamples(void** ptrs, const ddsi_sertype*, void* old, std::size_t oldcount, std::size_t count) {
  auto* fresh = new RawSample[count];
  auto* prev = static_cast<RawSample*>(old);
  for (std::size_t i = 0; i < std::min(oldcount, count); ++i) fresh[i].bytes = std::move(prev[i].bytes);
  delete[] prev;
  for (std::size_t i = 0; i < count; ++i) ptrs[i] = &fresh[i];
}

void FreeSamples(const ddsi_sertype*, void** ptrs, std::size_t count, dds_free_op_t op) {
  if (count == 0 || ptrs == nullptr || ptrs[0] == nullptr) return;
  auto* s = static_cast<RawSample*>(ptrs[0]);
  if (op & DDS_FREE_ALL_BIT) {
    delete[] s;
  } else {
    for (std::size_t i = 0; i < count; ++i) static_cast<RawSample*>(ptrs[i])->bytes.clear();
  }
}

bool Equal(const ddsi_sertype* a, const ddsi_sertype* b) {
  return a->allowed_data_representation == b->allowed_data_representation;
}
std::uint32_t Hash(const ddsi_sertype*) { return 0; }

std::size_t SerializedSize(const ddsi_sertype*, const void* sample) {
  return static_cast<const RawSample*>(sample)->bytes.size();
}

bool SerializeInto(const ddsi_sertype*, const void* sample, void* dst, std::size_t size) {
  const auto& b = static_cast<const RawSample*>(sample)->bytes;
  if (size < b.size()) return false;
  std::memcpy(dst, b.data(), b.size());
  return true;
}

const ddsi_sertype_ops kSertypeOps = {
    .version = ddsi_sertype_v0,
    .arg = nullptr,
    .free = FreeType,
    .zero_samples = ZeroSamples,
    .realloc_samples = ReallocSamples,
    .free_samples = FreeSamples,
    .equal = Equal,
    .hash = Hash,
    .type_id = nullptr,
    .type_map = nullptr,
    .type_info = nullptr,
    .derive_sertype = nullptr,
    .get_serialized_size = SerializedSize,
    .serialize_into = SerializeInto,
};

}  // namespace

ddsi_sertype* CreateRawSertype(const std::string& dds_type_name, bool xcdr2) {
  auto* t = new RawSertype();
  ddsi_sertype_init_flags(t, dds_type_name.c_str(), &kSertypeOps, &kSerdataOps, DDSI_SERTYPE_FLAG_TOPICKIND_NO_KEY);
  t->allowed_data_representation =
      DDS_DATA_REPRESENTATION_FLAG_XCDR1 | (xcdr2 ? DDS_DATA_REPRESENTATION_FLAG_XCDR2 : 0u);
  return t;
}

RawSerdata* MakeSerdata(const ddsi_sertype* type, const std::uint8_t* data, std::size_t size) {
  RawSerdata* d = New(type, SDK_DATA);
  if (d != nullptr) d->Assign(data, size);
  return d;
}

dds_entity_t CreateRawTopic(dds_entity_t participant, const std::string& name, const std::string& dds_type_name,
                            bool xcdr2) {
  ddsi_sertype* st = CreateRawSertype(dds_type_name, xcdr2);
  ddsi_sertype* given = st;
  const dds_entity_t topic = dds_create_topic_sertype(participant, name.c_str(), &st, nullptr, nullptr, nullptr);
  // On failure the sertype is still ours; on success Cyclone owns it (or an equal one it had).
  if (topic < 0) ddsi_sertype_free(given);
  return topic;
}

}  // namespace rsoi::framework::ros2dds
