#pragma once
/// @file
/// Typed, read-only access to an instance's `config` object. Every failure names the source file
/// and the JSON pointer of the offending value, what was expected and what was found.

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "rsoi/export.hpp"

namespace rsoi {

/// A bad configuration value: what() reads "FILE: /instances/0/config/rate: expected ..., got ...".
class RSOI_EXPORT ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& source, std::string pointer, const std::string& message);
  ~ConfigError() override;
  const std::string& pointer() const { return pointer_; }

 private:
  std::string pointer_;
};

/// One JSON object (or value) of a configuration, with the pointer where it sits in its document.
///
/// Supported `Get<T>` types: bool, int, std::int64_t, std::uint64_t, double, std::string,
/// std::vector<double>, std::vector<int>, std::vector<std::string>, Config, std::vector<Config>,
/// and Eigen::Vector3d (from an array of 3 numbers).
class RSOI_EXPORT Config {
 public:
  /// An empty object.
  Config();
  /// Parses JSON text. `source` names the file in messages; `pointer` is where the text sits
  /// inside it (e.g. "/instances/2/config"). Throws ConfigError on a syntax error.
  static Config Parse(std::string_view json_text, std::string source = "<config>", std::string pointer = "");

  bool Has(std::string_view key) const;
  bool IsObject() const;
  /// Keys of this object, sorted.
  std::vector<std::string> Keys() const;

  /// The value at `key`; throws ConfigError if it is missing or of the wrong type.
  template <class T>
  T Get(std::string_view key) const;
  /// The value at `key`, or `fallback` when the key is absent; wrong types still throw.
  template <class T>
  T Get(std::string_view key, const T& fallback) const {
    return Has(key) ? Get<T>(key) : fallback;
  }
  /// This value itself, converted.
  template <class T>
  T As() const;

  /// Throws a ConfigError at `key` (for checks a JSON Schema cannot express).
  [[noreturn]] void Fail(std::string_view key, const std::string& message) const;

  const std::string& source() const;
  /// JSON pointer of this value in its source document.
  const std::string& pointer() const;
  /// "source: /pointer/key".
  std::string Where(std::string_view key) const;
  std::string Dump() const;

  struct Impl;

 private:
  Config(std::shared_ptr<const Impl> root, const void* node, std::string pointer);
  Config At(std::string_view key) const;
  std::shared_ptr<const Impl> root_;
  const void* node_;  // the nlohmann::json value inside root_
  std::string pointer_;
};

}  // namespace rsoi
