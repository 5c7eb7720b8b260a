#pragma once
// The conformance rig: instances of one plugin, driven directly (no manifest), with generated
// inputs on every input port and a tap on every output.
#include <memory>
#include <string>
#include <vector>

#include "exec/instance.hpp"
#include "loader/library.hpp"
#include "transport/intra/channel.hpp"

namespace rsoi::testing::detail {

class Rig : public rsoi::detail::RuntimeServices {
 public:
  struct Tap {
    std::string port;
    const TypeOps* type;
    std::unique_ptr<framework::IntraChannel> channel;
  };

  /// How outputs are captured: every sample (a deep queue, for comparing runs) or only the latest
  /// (one reused slot, as a deployed connection in steady state: for counting allocations, since
  /// copying a message with vectors into a fresh slot allocates once per slot).
  enum class Capture { kAll, kLatest };

  /// `connect_inputs` false leaves every input unconnected (the absent-input case).
  Rig(const framework::PluginInfo& info, std::shared_ptr<framework::PluginLibrary> library, int instances,
      bool connect_inputs, Capture capture = Capture::kAll);
  ~Rig() override;

  int size() const { return static_cast<int>(instances_.size()); }
  framework::Instance& instance(int i) { return *instances_[static_cast<std::size_t>(i)]; }
  /// Configures (a fresh Config from `config_json`) and activates every instance.
  bool Start(const std::string& config_json, const std::string& source);
  /// Advances time by one period, writes one generated sample on every connected input when
  /// `feed`, then steps every instance in order.
  void Step(bool feed);
  TimeNs now() const { return now_; }
  TimeNs period() const { return period_; }
  std::vector<Tap>& taps(int i) { return taps_[static_cast<std::size_t>(i)]; }
  /// Inputs of a type the rig cannot generate (left unconnected).
  const std::vector<std::string>& unfed() const { return unfed_; }
  const std::vector<std::string>& log() const { return log_; }

  /// Wraps Step with the allocation counter; returns allocations made inside the steps.
  std::uint64_t StepCountingAllocations(bool feed);

  void Log(const std::string& instance_id, LogLevel level, std::string_view message) override;
  std::string OutputDirectory() const override { return output_dir_; }
  std::vector<std::string> DataDirectories() const override { return framework::DataSearchPath({}); }

 private:
  void Advance(bool feed);
  struct Feed {
    const TypeOps* type;
    std::unique_ptr<framework::IntraChannel> channel;
    void* sample;
  };
  std::shared_ptr<framework::PluginLibrary> library_;  // destroyed last
  std::vector<Feed> feeds_;
  std::vector<std::vector<Tap>> taps_;
  std::vector<std::unique_ptr<framework::Instance>> instances_;  // destroyed first
  std::vector<std::string> unfed_;
  std::vector<std::string> log_;
  std::string output_dir_;
  TimeNs now_ = 0;
  TimeNs period_ = 1'000'000;
  std::uint64_t k_ = 0;
  bool started_ = false;
};

/// Allocation counting (operator new is replaced in this library).
void BeginCountingAllocations();
std::uint64_t EndCountingAllocations();
/// False when another operator new takes precedence (a sanitizer's), so counts would read zero.
bool AllocationCountingWorks();

}  // namespace rsoi::testing::detail
