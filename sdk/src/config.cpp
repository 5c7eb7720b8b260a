#include "rsoi/config.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace rsoi {

using nlohmann::json;

struct Config::Impl {
  json document;
  std::string source;
};

namespace {

std::string EscapePointerToken(std::string_view key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

std::string Describe(const json& v) {
  std::string text = v.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  switch (v.type()) {
    case json::value_t::string:
      return text;
    case json::value_t::object:
      return "an object";
    case json::value_t::array:
      return "an array " + text;
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return text;
    default:
      return text;
  }
}

const json& Node(const void* p) { return *static_cast<const json*>(p); }

}  // namespace

ConfigError::ConfigError(const std::string& source, std::string pointer, const std::string& message)
    : std::runtime_error(source + ": " + (pointer.empty() ? std::string("/") : pointer) + ": " + message),
      pointer_(std::move(pointer)) {}
ConfigError::~ConfigError() = default;

Config::Config() : Config(std::make_shared<Impl>(Impl{json::object(), "<config>"}), nullptr, "") {
  node_ = &root_->document;
}

Config::Config(std::shared_ptr<const Impl> root, const void* node, std::string pointer)
    : root_(std::move(root)), node_(node), pointer_(std::move(pointer)) {}

Config Config::Parse(std::string_view json_text, std::string source, std::string pointer) {
  auto impl = std::make_shared<Impl>();
  impl->source = std::move(source);
  try {
    impl->document = json::parse(json_text);
  } catch (const json::parse_error& e) {
    throw ConfigError(impl->source, pointer, std::string("invalid JSON: ") + e.what());
  }
  const void* node = &impl->document;
  return Config(std::move(impl), node, std::move(pointer));
}

bool Config::IsObject() const { return Node(node_).is_object(); }

bool Config::Has(std::string_view key) const {
  const json& n = Node(node_);
  return n.is_object() && n.find(key) != n.end();
}

std::vector<std::string> Config::Keys() const {
  std::vector<std::string> keys;
  const json& n = Node(node_);
  if (n.is_object()) {
    for (const auto& item : n.items()) keys.push_back(item.key());
  }
  return keys;
}

const std::string& Config::source() const { return root_->source; }
const std::string& Config::pointer() const { return pointer_; }
std::string Config::Where(std::string_view key) const {
  return root_->source + ": " + pointer_ + "/" + EscapePointerToken(key);
}
std::string Config::Dump() const { return Node(node_).dump(); }

void Config::Fail(std::string_view key, const std::string& message) const {
  throw ConfigError(root_->source, pointer_ + "/" + EscapePointerToken(key), message);
}

Config Config::At(std::string_view key) const {
  const json& n = Node(node_);
  const std::string child_pointer = pointer_ + "/" + EscapePointerToken(key);
  if (!n.is_object()) throw ConfigError(root_->source, pointer_, "expected an object, got " + Describe(n));
  auto it = n.find(key);
  if (it == n.end()) throw ConfigError(root_->source, child_pointer, "missing required value");
  return Config(root_, &*it, child_pointer);
}

namespace {

[[noreturn]] void TypeError(const Config& c, const json& v, const char* expected) {
  throw ConfigError(c.source(), c.pointer(), std::string("expected ") + expected + ", got " + Describe(v));
}

template <class T>
T Convert(const Config& c, const json& v);

template <>
bool Convert<bool>(const Config& c, const json& v) {
  if (!v.is_boolean()) TypeError(c, v, "true or false");
  return v.get<bool>();
}
template <>
double Convert<double>(const Config& c, const json& v) {
  if (!v.is_number()) TypeError(c, v, "a number");
  return v.get<double>();
}
template <>
std::int64_t Convert<std::int64_t>(const Config& c, const json& v) {
  if (v.is_number_integer()) return v.get<std::int64_t>();
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (d == static_cast<double>(static_cast<std::int64_t>(d))) return static_cast<std::int64_t>(d);
  }
  TypeError(c, v, "an integer");
}
template <>
int Convert<int>(const Config& c, const json& v) {
  const std::int64_t i = Convert<std::int64_t>(c, v);
  if (i < INT32_MIN || i > INT32_MAX) TypeError(c, v, "a 32-bit integer");
  return static_cast<int>(i);
}
template <>
std::uint64_t Convert<std::uint64_t>(const Config& c, const json& v) {
  if (v.is_number_unsigned()) return v.get<std::uint64_t>();
  const std::int64_t i = Convert<std::int64_t>(c, v);
  if (i < 0) TypeError(c, v, "a non-negative integer");
  return static_cast<std::uint64_t>(i);
}
template <>
std::string Convert<std::string>(const Config& c, const json& v) {
  if (!v.is_string()) TypeError(c, v, "a string");
  return v.get<std::string>();
}

}  // namespace

template <class T>
T Config::As() const {
  const json& v = Node(node_);
  if constexpr (std::is_same_v<T, Config>) {
    return *this;
  } else if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
      TypeError(*this, v, "an array of 3 numbers");
    }
    return Eigen::Vector3d(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
  } else if constexpr (std::is_same_v<T, std::vector<Config>> || std::is_same_v<T, std::vector<double>> ||
                       std::is_same_v<T, std::vector<int>> || std::is_same_v<T, std::vector<std::string>>) {
    if (!v.is_array()) TypeError(*this, v, "an array");
    T out;
    out.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      Config item(root_, &v[i], pointer_ + "/" + std::to_string(i));
      out.push_back(item.As<typename T::value_type>());
    }
    return out;
  } else {
    return Convert<T>(*this, v);
  }
}

template <class T>
T Config::Get(std::string_view key) const {
  return At(key).As<T>();
}

#define RSOI_CONFIG_INSTANTIATE(T)              \
  template RSOI_EXPORT T Config::As<T>() const; \
  template RSOI_EXPORT T Config::Get<T>(std::string_view key) const;

RSOI_CONFIG_INSTANTIATE(bool)
RSOI_CONFIG_INSTANTIATE(int)
RSOI_CONFIG_INSTANTIATE(std::int64_t)
RSOI_CONFIG_INSTANTIATE(std::uint64_t)
RSOI_CONFIG_INSTANTIATE(double)
RSOI_CONFIG_INSTANTIATE(std::string)
RSOI_CONFIG_INSTANTIATE(std::vector<double>)
RSOI_CONFIG_INSTANTIATE(std::vector<int>)
RSOI_CONFIG_INSTANTIATE(std::vector<std::string>)
RSOI_CONFIG_INSTANTIATE(Config)
RSOI_CONFIG_INSTANTIATE(std::vector<Config>)
RSOI_CONFIG_INSTANTIATE(Eigen::Vector3d)
#undef RSOI_CONFIG_INSTANTIATE

}  // namespace rsoi
