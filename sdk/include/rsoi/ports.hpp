#pragma once
/// @file
/// Typed ports. A component declares each port with one named, typed call that returns a handle
/// (Component::DeclareInput<T>, DeclareOutput<T>); the runtime connects handles through channels
/// it owns, after checking type names and versions on both ends.

#include <cstdint>
#include <string>
#include <vector>

#include "rsoi/export.hpp"
#include "rsoi/status.hpp"
#include "rsoi/time.hpp"
#include "rsoi/type.hpp"

namespace rsoi {

enum class PortDirection : std::uint8_t { kInput, kOutput };
constexpr std::string_view ToString(PortDirection d) { return d == PortDirection::kInput ? "input" : "output"; }

/// Options given with a port declaration.
struct PortOptions {
  std::string units;     ///< SI units, e.g. "N", "m", "m/s"; empty if dimensionless
  std::string doc;       ///< one sentence on what flows through the port
  bool required = true;  ///< inputs only: validation refuses a deployment leaving it unconnected
};

/// What the runtime and the conformance suite know of a declared port.
struct PortSpec {
  std::string name;
  PortDirection direction = PortDirection::kInput;
  std::string type_name;  ///< "rsoi.msg.Wrench", or "*" for an input that accepts any type
  int type_version = 0;
  PortOptions options;
  std::string FullType() const {
    return type_name == kAnyTypeName ? std::string(kAnyTypeName) : FullTypeName(type_name, type_version);
  }
};

namespace detail {

/// Bookkeeping of the sample last read on an input.
struct SampleInfo {
  TimeNs write_time = 0;
  std::uint64_t seq = 0;
};

/// Implemented by the runtime: the writing end of one connection.
class RSOI_EXPORT ChannelWriter {
 public:
  virtual ~ChannelWriter();
  virtual void Push(const void* value, TimeNs now) = 0;
};

/// Implemented by the runtime: the reading end of one connection.
class RSOI_EXPORT ChannelReader {
 public:
  virtual ~ChannelReader();
  /// Copies the next sample (queue) or the newest unread one (latest) into dst; false if none.
  virtual bool Pop(void* dst, SampleInfo* info) = 0;
  /// The type of the values this channel carries (the writer's).
  virtual const TypeOps& type() const = 0;
  /// Called once each time the input goes from fresh to stale.
  virtual void NoteStale() = 0;
};

struct PortAccess;

}  // namespace detail

class RSOI_EXPORT PortBase {
 public:
  virtual ~PortBase();
  PortBase(const PortBase&) = delete;
  PortBase& operator=(const PortBase&) = delete;
  const PortSpec& spec() const { return spec_; }
  const std::string& name() const { return spec_.name; }

 protected:
  PortBase(PortSpec spec, const TypeOps* ops) : spec_(std::move(spec)), ops_(ops) {}
  const TimeNs* now_ = nullptr;

 private:
  friend struct detail::PortAccess;
  PortSpec spec_;
  const TypeOps* ops_;  // nullptr for an any-type input
};

class RSOI_EXPORT InputPortBase : public PortBase {
 public:
  /// Status of the last Read().
  ReadStatus status() const { return status_; }
  /// Age of the held sample (runtime time since it was written); 0 without data.
  TimeNs age() const;
  bool connected() const { return reader_ != nullptr; }
  /// The connection's max_age (0: none).
  TimeNs max_age() const { return max_age_ns_; }

 protected:
  using PortBase::PortBase;
  ReadStatus ReadInto(void* storage);
  detail::ChannelReader* reader_ = nullptr;

 private:
  friend struct detail::PortAccess;
  TimeNs max_age_ns_ = 0;
  detail::SampleInfo last_;
  bool has_data_ = false;
  bool stale_ = false;
  ReadStatus status_ = ReadStatus::kNoData;
};

/// A typed input. Read() once per step, then use value() if IsFresh(status).
template <Message T>
class InputPort final : public InputPortBase {
 public:
  explicit InputPort(PortSpec spec) : InputPortBase(std::move(spec), &TypeOpsOf<T>()) {}
  ReadStatus Read() { return ReadInto(&value_); }
  /// The last sample read (default-constructed before the first).
  const T& value() const { return value_; }

 private:
  T value_{};
};

/// An input that accepts any message type (type name "*"), for recorders and bridges.
class RSOI_EXPORT AnyInputPort final : public InputPortBase {
 public:
  explicit AnyInputPort(PortSpec spec) : InputPortBase(std::move(spec), nullptr) {}
  ~AnyInputPort() override;
  ReadStatus Read();
  /// The connected writer's type, or nullptr when unconnected.
  const TypeOps* type() const { return reader_ ? &reader_->type() : nullptr; }
  /// The last sample read, or nullptr before the first.
  const void* value() const { return status() == ReadStatus::kNoData ? nullptr : storage_; }

 private:
  void* storage_ = nullptr;
  const TypeOps* storage_type_ = nullptr;  // the writer's type; its library outlives this port
};

class RSOI_EXPORT OutputPortBase : public PortBase {
 public:
  bool connected() const { return !writers_.empty(); }
  std::uint64_t writes() const { return writes_; }

 protected:
  using PortBase::PortBase;
  void WriteErased(const void* value) {
    ++writes_;
    for (detail::ChannelWriter* w : writers_) w->Push(value, *now_);
  }

 private:
  friend struct detail::PortAccess;
  std::vector<detail::ChannelWriter*> writers_;
  std::uint64_t writes_ = 0;
};

/// A typed output. Write() hands the value to every connected input (copies of small values;
/// shared buffers for images and clouds).
template <Message T>
class OutputPort final : public OutputPortBase {
 public:
  explicit OutputPort(PortSpec spec) : OutputPortBase(std::move(spec), &TypeOpsOf<T>()) {}
  void Write(const T& value) { WriteErased(&value); }
};

namespace detail {

/// The runtime's access to port internals. Not for plugin code.
struct RSOI_EXPORT PortAccess {
  static void SetClock(PortBase& port, const TimeNs* now) { port.now_ = now; }
  static void BindReader(InputPortBase& port, ChannelReader* reader, TimeNs max_age_ns) {
    port.reader_ = reader;
    port.max_age_ns_ = max_age_ns;
  }
  static void AddWriter(OutputPortBase& port, ChannelWriter* writer) { port.writers_.push_back(writer); }
  static void Unbind(PortBase& port);
  /// TypeOps of a typed port's declared type; nullptr for "*".
  static const TypeOps* DeclaredType(const PortBase& port) { return port.ops_; }
};

}  // namespace detail
}  // namespace rsoi
