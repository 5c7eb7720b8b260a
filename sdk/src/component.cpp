#include "rsoi/component.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace rsoi {
namespace {
const TimeNs kTimeZero = 0;
}

namespace detail {
RuntimeServices::~RuntimeServices() = default;

void ComponentAccess::Setup(Component& c, std::string instance_id, RuntimeServices* services, const TimeNs* now,
                            TimeNs period_ns, std::uint64_t seed) {
  c.instance_id_ = std::move(instance_id);
  c.services_ = services;
  c.now_ = now;
  c.period_ns_ = period_ns;
  c.seed_ = seed;
  for (auto& p : c.ports_) PortAccess::SetClock(*p, now);
}
}  // namespace detail

Component::Component() : now_(&kTimeZero) {}
Component::~Component() = default;

PortBase* Component::FindPort(std::string_view name) const {
  for (const auto& p : ports_) {
    if (p->name() == name) return p.get();
  }
  return nullptr;
}

PortSpec Component::MakeSpec(std::string name, PortDirection dir, std::string_view type, int version,
                             PortOptions options) {
  PortSpec spec;
  spec.name = std::move(name);
  spec.direction = dir;
  spec.type_name = std::string(type);
  spec.type_version = version;
  spec.options = std::move(options);
  return spec;
}

void Component::CheckNewPortName(const std::string& name) const {
  if (name.empty()) throw std::invalid_argument("rsoi: a port name must not be empty");
  if (FindPort(name) != nullptr) {
    throw std::invalid_argument("rsoi: port \"" + name + "\" is declared twice");
  }
  for (char ch : name) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_';
    if (!ok) {
      throw std::invalid_argument("rsoi: port name \"" + name + "\" may hold only letters, digits and '_'");
    }
  }
}

AnyInputPort& Component::DeclareAnyInput(std::string name, PortOptions options) {
  return Add<AnyInputPort>(MakeSpec(std::move(name), PortDirection::kInput, kAnyTypeName, 0, std::move(options)));
}

CallbackReturn Component::OnConfigure(const Config&) { return CallbackReturn::kSuccess; }
CallbackReturn Component::OnActivate() { return CallbackReturn::kSuccess; }
CallbackReturn Component::OnDeactivate() { return CallbackReturn::kSuccess; }
CallbackReturn Component::OnCleanup() { return CallbackReturn::kSuccess; }
void Component::OnSafeState() {}

std::string Component::OutputPath(std::string_view file_name) const {
  const std::string dir = services_ != nullptr ? services_->OutputDirectory() : std::string(".");
  return (std::filesystem::path(dir) / std::filesystem::path(file_name)).string();
}

std::string Component::FindDataFile(std::string_view path) const {
  namespace fs = std::filesystem;
  const fs::path p(path);
  std::error_code ec;
  if (p.is_absolute()) {
    if (fs::exists(p, ec)) return p.string();
    throw std::runtime_error("data file " + p.string() + " does not exist");
  }
  std::vector<std::string> dirs = services_ != nullptr ? services_->DataDirectories() : std::vector<std::string>{"."};
  std::string searched;
  for (const auto& d : dirs) {
    const fs::path candidate = fs::path(d) / p;
    if (fs::exists(candidate, ec)) return candidate.lexically_normal().string();
    searched += (searched.empty() ? "" : ", ") + d;
  }
  throw std::runtime_error("data file \"" + p.string() + "\" not found; searched " + searched);
}

void Component::Log(LogLevel level, std::string_view message) const {
  if (services_ != nullptr) {
    services_->Log(instance_id_, level, message);
  } else {
    std::fprintf(stderr, "[%s] %.*s\n", instance_id_.c_str(), static_cast<int>(message.size()), message.data());
  }
}

}  // namespace rsoi
