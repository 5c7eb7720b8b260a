#include "rig.hpp"

#include "rsoi/export.hpp"

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <vector>

#include "exec/deployment.hpp"
#include "samples.hpp"

// ---- allocation counting -----------------------------------------------------------------------
// The replacement operator new counts while a thread has counting switched on; it is active in
// every process that loads this library (conformance tests and the rsoi binary) and costs one
// thread-local test per allocation otherwise.
namespace {
thread_local bool t_counting = false;
thread_local std::uint64_t t_allocations = 0;

void* Allocate(std::size_t n) {
  if (t_counting) ++t_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
}  // namespace

RSOI_EXPORT void* operator new(std::size_t n) { return Allocate(n); }
RSOI_EXPORT void* operator new[](std::size_t n) { return Allocate(n); }
RSOI_EXPORT void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return Allocate(n);
  } catch (...) {
    return nullptr;
  }
}
RSOI_EXPORT void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return Allocate(n);
  } catch (...) {
    return nullptr;
  }
}
RSOI_EXPORT void operator delete(void* p) noexcept { std::free(p); }
RSOI_EXPORT void operator delete[](void* p) noexcept { std::free(p); }
RSOI_EXPORT void operator delete(void* p, std::size_t) noexcept { std::free(p); }
RSOI_EXPORT void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace rsoi::testing::detail {

void BeginCountingAllocations() {
  t_allocations = 0;
  t_counting = true;
}
std::uint64_t EndCountingAllocations() {
  t_counting = false;
  return t_allocations;
}

bool AllocationCountingWorks() {
  BeginCountingAllocations();
  auto* probe = new std::vector<int>(4);  // through operator new, whoever provides it
  delete probe;
  return EndCountingAllocations() > 0;
}

Rig::Rig(const framework::PluginInfo& info, std::shared_ptr<framework::PluginLibrary> library, int instances,
         bool connect_inputs, Capture capture)
    : library_(std::move(library)),
      output_dir_((std::filesystem::temp_directory_path() / ("rsoi_conformance_" + info.name)).string()) {
  std::filesystem::create_directories(output_dir_);
  if (info.trigger.kind == framework::TriggerSpec::Kind::kPeriodic) period_ = FromSeconds(1.0 / info.trigger.rate_hz);
  taps_.resize(static_cast<std::size_t>(instances));
  for (int i = 0; i < instances; ++i) {
    framework::InstanceDecl decl;
    decl.id = "dut" + std::to_string(i);
    framework::LoadedComponent loaded;
    loaded.library = library_;
    loaded.component = library_->Create();
    Component& c = *loaded.component;
    rsoi::detail::ComponentAccess::Setup(c, decl.id, this, &now_, period_, framework::DeriveSeed(0, decl.id));
    for (const auto& port : c.ports()) {
      const PortSpec& spec = port->spec();
      if (auto* out = dynamic_cast<OutputPortBase*>(port.get())) {
        const TypeOps* type = rsoi::detail::PortAccess::DeclaredType(*out);
        auto channel = capture == Capture::kAll
                           ? std::make_unique<framework::IntraChannel>(*type, framework::Policy::kQueue, 100'000, false)
                           : std::make_unique<framework::IntraChannel>(*type, framework::Policy::kLatest, 1, false);
        Tap tap{spec.name, type, std::move(channel)};
        rsoi::detail::PortAccess::AddWriter(*out, tap.channel.get());
        taps_[static_cast<std::size_t>(i)].push_back(std::move(tap));
        continue;
      }
      if (!connect_inputs) continue;
      // A standard type, or the plugin's own type when it has a field list (its samples are
      // generated from that list like the standard ones').
      const TypeOps* declared = rsoi::detail::PortAccess::DeclaredType(*port);
      const TypeOps* type =
          spec.type_name == kAnyTypeName ? StandardType("rsoi.msg.Wrench/1") : StandardType(spec.FullType());
      if (type == nullptr && declared != nullptr && declared->description != nullptr) type = declared;
      if (type == nullptr) {
        if (i == 0) unfed_.push_back(spec.name + " (" + spec.FullType() + ")");
        continue;
      }
      Feed feed{type, std::make_unique<framework::IntraChannel>(*type, framework::Policy::kLatest, 1, false),
                type->create()};
      rsoi::detail::PortAccess::BindReader(*dynamic_cast<InputPortBase*>(port.get()), feed.channel.get(), 5 * period_);
      feeds_.push_back(std::move(feed));
    }
    instances_.push_back(std::make_unique<framework::Instance>(decl, info, std::move(loaded)));
  }
}

Rig::~Rig() {
  for (auto& inst : instances_) inst->Finalize(now_);
  instances_.clear();
  for (auto& f : feeds_) f.type->destroy(f.sample);
  feeds_.clear();
  taps_.clear();
  std::error_code ec;
  std::filesystem::remove_all(output_dir_, ec);
}

bool Rig::Start(const std::string& config_json, const std::string& source) {
  for (auto& inst : instances_) {
    const Config config = Config::Parse(config_json, source, "/config");
    if (!inst->Configure(config) || !inst->Activate(now_)) return false;
  }
  return true;
}

void Rig::Advance(bool feed) {
  now_ += period_;
  if (feed) {
    for (auto& f : feeds_) {
      (void)FillSample(*f.type, f.sample, k_, now_);
      f.channel->Push(f.sample, now_);
    }
  }
  ++k_;
}

void Rig::Step(bool feed) {
  Advance(feed);
  for (auto& inst : instances_) inst->Step();
}

std::uint64_t Rig::StepCountingAllocations(bool feed) {
  Advance(feed);
  BeginCountingAllocations();
  for (auto& inst : instances_) inst->Step();
  return EndCountingAllocations();
}

void Rig::Log(const std::string& instance_id, LogLevel, std::string_view message) {
  if (log_.size() < 100) log_.push_back(instance_id + ": " + std::string(message));
}

}  // namespace rsoi::testing::detail
