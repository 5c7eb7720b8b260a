#include "transport/intra/channel.hpp"

#include <mutex>

namespace rsoi::framework {

namespace {
void Allocate(const TypeOps& type, std::vector<void*>& slots, std::size_t n) {
  slots.reserve(n);
  for (std::size_t i = 0; i < n; ++i) slots.push_back(type.create());
}
}  // namespace

IntraChannel::IntraChannel(const TypeOps& type, Policy policy, std::size_t depth, bool delayed)
    : type_(type), policy_(policy), delayed_(delayed) {
  const std::size_t n = policy == Policy::kQueue ? std::max<std::size_t>(depth, 1) : 1;
  Allocate(type_, visible_.slots, n);
  visible_.info.resize(n);
  if (delayed_) {
    Allocate(type_, staged_.slots, n);
    staged_.info.resize(n);
  }
}

IntraChannel::~IntraChannel() {
  for (void* p : visible_.slots) type_.destroy(p);
  for (void* p : staged_.slots) type_.destroy(p);
}

std::size_t IntraChannel::Reserve(Ring& ring) {
  const std::size_t cap = ring.slots.size();
  if (ring.count == cap) {
    // Full: the oldest sample gives way (keep-last semantics).
    if (policy_ == Policy::kQueue)
      ++stats_.dropped;
    else
      ++stats_.overwritten;
    ring.head = (ring.head + 1) % cap;
    --ring.count;
  }
  ++ring.count;
  return (ring.head + ring.count - 1) % cap;
}

void IntraChannel::PushInto(Ring& ring, const void* value, const rsoi::detail::SampleInfo& info) {
  const std::size_t tail = Reserve(ring);
  type_.copy(ring.slots[tail], value);
  ring.info[tail] = info;
}

void IntraChannel::Push(const void* value, TimeNs now) {
  std::lock_guard<SpinLock> guard(lock_);
  ++stats_.written;
  const rsoi::detail::SampleInfo info{now, ++seq_};
  PushInto(delayed_ ? staged_ : visible_, value, info);
}

void IntraChannel::Commit() {
  std::lock_guard<SpinLock> guard(lock_);
  const std::size_t cap = staged_.slots.size();
  while (staged_.count > 0) {
    // Swap slot pointers instead of copying values.
    const std::size_t src = staged_.head;
    const std::size_t dst = Reserve(visible_);
    std::swap(visible_.slots[dst], staged_.slots[src]);
    visible_.info[dst] = staged_.info[src];
    staged_.head = (staged_.head + 1) % cap;
    --staged_.count;
  }
}

bool IntraChannel::Pop(void* dst, rsoi::detail::SampleInfo* info) {
  std::lock_guard<SpinLock> guard(lock_);
  if (visible_.count == 0) return false;
  const std::size_t i = visible_.head;
  type_.copy(dst, visible_.slots[i]);
  *info = visible_.info[i];
  visible_.head = (visible_.head + 1) % visible_.slots.size();
  --visible_.count;
  ++stats_.read;
  return true;
}

bool IntraChannel::HasUnread() {
  std::lock_guard<SpinLock> guard(lock_);
  return visible_.count > 0;
}

ChannelStats IntraChannel::stats() const {
  std::lock_guard<SpinLock> guard(lock_);
  ChannelStats s = stats_;
  s.stale_events = stale_events_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace rsoi::framework
