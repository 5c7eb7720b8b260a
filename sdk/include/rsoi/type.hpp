#pragma once
/// @file
/// Message type identity across shared libraries: a registered, versioned name
/// ("rsoi.msg.Wrench/1"), never std::type_info, plus the few type-erased operations the runtime
/// needs to move values it cannot name at compile time.

#include <concepts>
#include <string>
#include <string_view>

#include "rsoi/fields.hpp"

namespace rsoi {

/// Type-erased operations on one message type. Instances live in the library that declared the
/// port; the runtime keeps that library loaded while any value created through them is alive.
struct TypeOps {
  const char* name;  ///< "rsoi.msg.Wrench"
  int version;       ///< 1
  void* (*create)();
  void (*destroy)(void*) noexcept;
  void (*copy)(void* dst, const void* src);  ///< copy-assign; reuses dst's capacity
  /// The type's field list (rsoi/fields.hpp), or nullptr when it has none. Everything generic —
  /// CSV and JSON text, finiteness, equality, samples, the DDS wire — walks this.
  const ValueDescription* description;
};

/// A message type: default-constructible, copyable, with a versioned registered name.
template <class T>
concept Message = std::default_initializable<T> && std::copyable<T> && requires {
  { T::kTypeName } -> std::convertible_to<std::string_view>;
  { T::kTypeVersion } -> std::convertible_to<int>;
};

/// "rsoi.msg.Wrench/1".
inline std::string FullTypeName(std::string_view name, int version) {
  return std::string(name) + "/" + std::to_string(version);
}
template <Message T>
std::string FullTypeName() {
  return FullTypeName(T::kTypeName, T::kTypeVersion);
}

/// The type name an input uses to accept any message type (generic sinks, loggers, bridges).
inline constexpr std::string_view kAnyTypeName = "*";

template <Message T>
const TypeOps& TypeOpsOf() {
  static const TypeOps ops{
      T::kTypeName.data(),
      T::kTypeVersion,
      []() -> void* { return new T(); },
      [](void* p) noexcept { delete static_cast<T*>(p); },
      [](void* dst, const void* src) { *static_cast<T*>(dst) = *static_cast<const T*>(src); },
      [] {
        if constexpr (Described<T>) {
          return &DescriptionOf<T>();
        } else {
          return static_cast<const ValueDescription*>(nullptr);
        }
      }(),
  };
  return ops;
}

}  // namespace rsoi
