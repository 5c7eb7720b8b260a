// rsoi::testing::TestDeployment on the runtime: validation, deployment and taps as `rsoi run`
// builds them; only SDK types cross its header.
#include "rsoi/testing/deployment.hpp"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "exec/deployment.hpp"

namespace rsoi::testing {

namespace fs = std::filesystem;

namespace {

std::string Lines(const std::vector<std::string>& lines) {
  std::string all;
  for (const auto& l : lines) all += l + "\n";
  return all;
}

class ChannelTap final : public detail::TapQueue {
 public:
  explicit ChannelTap(const TypeOps& type)
      : type_(type), channel_(type, framework::Policy::kQueue, 1'000'000, /*delayed=*/false) {}
  bool Pop(void* dst) override {
    rsoi::detail::SampleInfo info;
    return channel_.Pop(dst, &info);
  }
  std::string_view type_name() const override { return type_.name; }
  int type_version() const override { return type_.version; }
  framework::IntraChannel& channel() { return channel_; }

 private:
  const TypeOps& type_;
  framework::IntraChannel channel_;
};

framework::ValidationOptions ValidationOptionsOf(const TestDeploymentOptions& o) {
  framework::ValidationOptions v;
  for (const auto& p : o.plugin_path) v.plugin_path.emplace_back(p);
  v.search_default_paths = o.search_default_paths;
  return v;
}

fs::path OutputDir(const TestDeploymentOptions& o) {
  if (!o.output_dir.empty()) return o.output_dir;
  static std::atomic<int> counter{0};
  return fs::temp_directory_path() /
         ("rsoi_test_" + std::to_string(getpid()) + "_" + o.name + "_" + std::to_string(counter++));
}

fs::path WriteManifest(const std::string& text, const fs::path& dir, const std::string& name) {
  fs::create_directories(dir);
  fs::path file = dir / (name + ".json");
  std::ofstream(file) << text;
  return file;
}

std::vector<std::string> ToStrings(const framework::Diagnostics& d) {
  std::vector<std::string> out;
  for (const auto& x : d) out.push_back(x.ToString());
  return out;
}

}  // namespace

InvalidManifest::InvalidManifest(std::vector<std::string> diagnostics)
    : std::runtime_error(Lines(diagnostics)), diagnostics_(std::move(diagnostics)) {}

detail::TapQueue::~TapQueue() = default;

struct TestDeployment::Impl {
  std::string output_dir;
  // Taps hold values made by the plugins' libraries: destroyed before the deployment.
  std::vector<std::unique_ptr<ChannelTap>> taps;
  std::unique_ptr<framework::Deployment> deployment;
  ~Impl() {
    taps.clear();
    deployment.reset();
  }
};

TestDeployment::TestDeployment(const std::string& manifest_json, TestDeploymentOptions options)
    : impl_(std::make_unique<Impl>()) {
  const fs::path dir = OutputDir(options);
  impl_->output_dir = (dir / "out").string();
  framework::Diagnostics d;
  auto v =
      framework::ValidateManifest(WriteManifest(manifest_json, dir, options.name), ValidationOptionsOf(options), d);
  if (!v) throw InvalidManifest(ToStrings(d));
  framework::RunOptions ro;
  ro.progress = false;
  ro.output_dir = impl_->output_dir;
  try {
    impl_->deployment = framework::Deployment::Create(std::move(*v), ro);
  } catch (const framework::SetupError& e) {
    throw std::runtime_error(Lines(ToStrings(e.diagnostics())));
  }
}

TestDeployment::~TestDeployment() {
  taps_.clear();
  impl_.reset();
}

detail::TapQueue& TestDeployment::AddTap(const std::string& instance, const std::string& port,
                                         std::string_view type_name, int type_version) {
  framework::Instance* inst = impl_->deployment->FindInstance(instance);
  if (inst == nullptr) throw std::invalid_argument("no instance \"" + instance + "\" in this deployment");
  auto* out = dynamic_cast<OutputPortBase*>(inst->component().FindPort(port));
  if (out == nullptr) throw std::invalid_argument("\"" + instance + "\" has no output \"" + port + "\"");
  const TypeOps& type = *rsoi::detail::PortAccess::DeclaredType(*out);
  if (type_name != type.name || type_version != type.version) {
    throw std::invalid_argument("\"" + instance + "." + port + "\" writes " + FullTypeName(type.name, type.version) +
                                ", not " + FullTypeName(type_name, type_version));
  }
  impl_->taps.push_back(std::make_unique<ChannelTap>(type));
  rsoi::detail::PortAccess::AddWriter(*out, &impl_->taps.back()->channel());
  return *impl_->taps.back();
}

int TestDeployment::Run() { return static_cast<int>(impl_->deployment->Run()); }

std::string TestDeployment::SummaryJson() const { return impl_->deployment->Summary().dump(2); }

InstanceOutcome TestDeployment::Instance(const std::string& id) const {
  const framework::Instance* inst = impl_->deployment->FindInstance(id);
  if (inst == nullptr) throw std::invalid_argument("no instance \"" + id + "\" in this deployment");
  InstanceOutcome o;
  o.state = ToString(inst->state());
  o.steps = inst->stats().steps;
  o.errors = inst->stats().errors;
  o.safe_states = inst->safe_states();
  o.last_error = inst->stats().last_error;
  return o;
}

const std::string& TestDeployment::output_dir() const { return impl_->output_dir; }

std::vector<std::string> TestDeployment::Errors(const std::string& manifest_json,
                                                const TestDeploymentOptions& options) {
  framework::Diagnostics d;
  const fs::path dir = OutputDir(options);
  if (framework::ValidateManifest(WriteManifest(manifest_json, dir, options.name), ValidationOptionsOf(options), d))
    return {};
  return ToStrings(d);
}

}  // namespace rsoi::testing
