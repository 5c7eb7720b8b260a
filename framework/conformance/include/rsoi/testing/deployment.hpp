#pragma once
/// @file
/// A whole deployment under test, as a plugin author writes it against the installed SDK:
/// manifest text in, every sample of any output port out, SDK types only.
///
///     rsoi::testing::TestDeployment d(R"({"rsoi": 1, "name": "t", "clock": "sim", ...})",
///                                     {.plugin_path = {MY_PLUGIN_DIR}});
///     auto& force = d.Tap<rsoi::msg::Wrench>("sensor", "wrench");
///     ASSERT_EQ(d.Run(), 0);
///     for (const auto& w : force.Drain()) ...;
///
/// The manifest is validated as `rsoi validate` does (all three stages, the plugins' schemas),
/// built and run as `rsoi run` does, under the manifest's clock.

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "rsoi/export.hpp"
#include "rsoi/type.hpp"

namespace rsoi::testing {

/// An invalid manifest: what() is every diagnostic, one "file: pointer: message" line each.
class RSOI_EXPORT InvalidManifest : public std::runtime_error {
 public:
  explicit InvalidManifest(std::vector<std::string> diagnostics);
  const std::vector<std::string>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<std::string> diagnostics_;
};

/// How an instance did, from the run's summary.
struct InstanceOutcome {
  std::string state;  ///< "finalized", "error", ...
  std::uint64_t steps = 0;
  std::uint64_t errors = 0;
  std::uint64_t safe_states = 0;
  std::string last_error;  ///< "OnStep: ..." ("" : none)
};

namespace detail {
/// The type-erased end of a tap: a deep queue on one output port.
class RSOI_EXPORT TapQueue {
 public:
  virtual ~TapQueue();
  /// Copies the oldest sample not yet taken into `dst` (a value of the port's type).
  virtual bool Pop(void* dst) = 0;
  virtual std::string_view type_name() const = 0;
  virtual int type_version() const = 0;
};
}  // namespace detail

/// Every sample an output port writes during the run, in order.
template <Message T>
class Tap {
 public:
  explicit Tap(detail::TapQueue& queue) : queue_(&queue) {}
  /// The samples written since the last Drain.
  std::vector<T> Drain() {
    std::vector<T> all;
    T v;
    while (queue_->Pop(&v)) all.push_back(v);
    return all;
  }

 private:
  detail::TapQueue* queue_;
};

struct TestDeploymentOptions {
  std::vector<std::string> plugin_path;  ///< directories searched for plugin.json files
  bool search_default_paths = false;     ///< also RSOI_PLUGIN_PATH and the install
  std::string output_dir;                ///< "" : a fresh directory under the system's temp dir
  std::string name = "test";             ///< the manifest file's name there (for messages)
};

class RSOI_EXPORT TestDeployment {
 public:
  /// Writes `manifest_json` to <output_dir>/<name>.json, validates and builds it. Throws
  /// InvalidManifest when the manifest is refused, std::runtime_error when set-up fails.
  TestDeployment(const std::string& manifest_json, TestDeploymentOptions options);
  ~TestDeployment();
  TestDeployment(const TestDeployment&) = delete;
  TestDeployment& operator=(const TestDeployment&) = delete;

  /// A tap on `instance.port` (an output). Throws std::invalid_argument naming what is wrong: no
  /// such instance or output, or T is not the port's type.
  template <Message T>
  Tap<T>& TapOutput(const std::string& instance, const std::string& port) {
    detail::TapQueue& q = AddTap(instance, port, T::kTypeName, T::kTypeVersion);
    taps_.push_back(std::make_unique<TapHolder<T>>(q));
    return static_cast<TapHolder<T>&>(*taps_.back()).tap;
  }

  /// Runs to the end of the manifest's duration (or a critical stop); the exit code of `rsoi run`.
  int Run();
  /// The run's summary.json, as text.
  std::string SummaryJson() const;
  /// Throws std::invalid_argument when no instance has this id.
  InstanceOutcome Instance(const std::string& id) const;
  const std::string& output_dir() const;

  /// The diagnostics of a manifest expected to be invalid (empty when it is valid).
  static std::vector<std::string> Errors(const std::string& manifest_json, const TestDeploymentOptions& options);

 private:
  struct TapBase {
    virtual ~TapBase() = default;
  };
  template <Message T>
  struct TapHolder final : TapBase {
    explicit TapHolder(detail::TapQueue& q) : tap(q) {}
    Tap<T> tap;
  };
  detail::TapQueue& AddTap(const std::string& instance, const std::string& port, std::string_view type_name,
                           int type_version);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<std::unique_ptr<TapBase>> taps_;
};

}  // namespace rsoi::testing
