// The generic algorithms over a message's field list (rsoi/fields.hpp): CSV and JSON text,
// finiteness, equality, samples and the standard-type registry. Each walks the type-erased
// ValueDescription tree once; nothing here names a message field.
#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <nlohmann/json.hpp>

#include "rsoi/msg/all.hpp"
#include "rsoi/msg/inspect.hpp"
#include "rsoi/msg/text.hpp"

namespace rsoi::msg {
namespace {

using Desc = ValueDescription;

void* Mut(const void* p) { return const_cast<void*>(p); }

template <class S>
S Load(const void* p) {
  S s;
  std::memcpy(&s, p, sizeof s);
  return s;
}

/// A scalar as double (for text and samples).
double ScalarValue(ValueKind k, const void* p) {
  switch (k) {
    case ValueKind::kBool:
      return *static_cast<const bool*>(p) ? 1.0 : 0.0;
    case ValueKind::kInt8:
      return Load<std::int8_t>(p);
    case ValueKind::kUInt8:
      return Load<std::uint8_t>(p);
    case ValueKind::kInt16:
      return Load<std::int16_t>(p);
    case ValueKind::kUInt16:
      return Load<std::uint16_t>(p);
    case ValueKind::kInt32:
      return Load<std::int32_t>(p);
    case ValueKind::kUInt32:
      return Load<std::uint32_t>(p);
    case ValueKind::kInt64:
      return static_cast<double>(Load<std::int64_t>(p));
    case ValueKind::kUInt64:
      return static_cast<double>(Load<std::uint64_t>(p));
    case ValueKind::kFloat32:
      return Load<float>(p);
    case ValueKind::kFloat64:
      return Load<double>(p);
    default:
      return 0.0;
  }
}

void AppendScalar(std::string& out, ValueKind k, const void* p) {
  char buf[32];
  switch (k) {
    case ValueKind::kBool:
      out += *static_cast<const bool*>(p) ? '1' : '0';
      return;
    case ValueKind::kInt8:
      out += std::to_string(Load<std::int8_t>(p));
      return;
    case ValueKind::kUInt8:
      out += std::to_string(Load<std::uint8_t>(p));
      return;
    case ValueKind::kInt16:
      out += std::to_string(Load<std::int16_t>(p));
      return;
    case ValueKind::kUInt16:
      out += std::to_string(Load<std::uint16_t>(p));
      return;
    case ValueKind::kInt32:
      out += std::to_string(Load<std::int32_t>(p));
      return;
    case ValueKind::kUInt32:
      out += std::to_string(Load<std::uint32_t>(p));
      return;
    case ValueKind::kInt64:
      out += std::to_string(Load<std::int64_t>(p));
      return;
    case ValueKind::kUInt64:
      out += std::to_string(Load<std::uint64_t>(p));
      return;
    case ValueKind::kFloat32:
      std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(Load<float>(p)));
      break;
    case ValueKind::kFloat64:
      std::snprintf(buf, sizeof buf, "%.9g", Load<double>(p));
      break;
    default:
      return;
  }
  out += buf;
}

std::string_view EnumName(const Desc& d, const void* p) {
  const std::uint8_t v = Load<std::uint8_t>(p);
  return v < d.enumerator_count ? d.enumerators[v] : std::string_view();
}

std::string Join(std::string_view prefix, std::string_view name) {
  if (prefix.empty()) return std::string(name);
  std::string s(prefix);
  s += '.';
  s += name;
  return s;
}

std::string Component(const Desc& array, std::string_view prefix, std::size_t i) {
  if (array.component_names != nullptr) return Join(prefix, array.component_names[i]);
  return std::string(prefix) + "[" + std::to_string(i) + "]";
}

// --- CSV -----------------------------------------------------------------------------------------

void AppendQuoted(std::string& row, std::string_view s) {
  row += '"';
  for (char c : s) {
    if (c == '"') row += '"';
    row += c;
  }
  row += '"';
}

/// The scalars of `value` joined by spaces (a sequence's cell).
void AppendFlat(std::string& out, const Desc& d, const void* value) {
  auto sep = [&] {
    if (!out.empty()) out += ' ';
  };
  switch (d.kind) {
    case ValueKind::kString:
      sep();
      out += *static_cast<const std::string*>(value);
      return;
    case ValueKind::kEnum:
      sep();
      out += EnumName(d, value);
      return;
    case ValueKind::kArray:
      for (std::size_t i = 0; i < d.count; ++i) AppendFlat(out, *d.element, d.element_at(Mut(value), i));
      return;
    case ValueKind::kSequence: {
      const std::size_t n = d.length(value);
      for (std::size_t i = 0; i < n; ++i) AppendFlat(out, *d.element, d.element_at(Mut(value), i));
      return;
    }
    case ValueKind::kShared:
      if (const void* p = d.pointee(value)) AppendFlat(out, *d.element, p);
      return;
    case ValueKind::kStruct:
      for (std::size_t i = 0; i < d.field_count; ++i) {
        AppendFlat(out, *d.fields[i].type, d.fields[i].get(Mut(value)));
      }
      return;
    default:
      sep();
      AppendScalar(out, d.kind, value);
      return;
  }
}

/// Walks the CSV columns of a value: `column(name)` for the header and `cell(name, desc, value)`
/// per cell; `value` is nullptr when only names are wanted. `in_payload`: inside a shared
/// payload, where sequences are summarised by their length.
template <class Visit>
void WalkCsv(const Desc& d, const void* value, const std::string& path, bool in_payload, Visit& visit) {
  switch (d.kind) {
    case ValueKind::kStruct:
      if (d.is_header) {
        const std::string prefix = path.empty() ? "" : path + ".";
        const auto* h = static_cast<const Header*>(value);
        visit.Stamp(prefix + "stamp_s", h);
        visit.Seq(prefix + "seq", h);
        visit.Frame(prefix + "frame_id", h);
        return;
      }
      for (std::size_t i = 0; i < d.field_count; ++i) {
        const FieldDescription& f = d.fields[i];
        // The top-level header is the row key: its columns carry no prefix.
        const std::string name = path.empty() && f.type->is_header ? "" : Join(path, f.name);
        WalkCsv(*f.type, value ? f.get(Mut(value)) : nullptr, name, in_payload, visit);
      }
      return;
    case ValueKind::kArray:
      for (std::size_t i = 0; i < d.count; ++i) {
        WalkCsv(*d.element, value ? d.element_at(Mut(value), i) : nullptr, Component(d, path, i), in_payload, visit);
      }
      return;
    case ValueKind::kSequence:
      if (in_payload) {
        visit.Size(path + ".size", value ? d.length(value) : 0);
      } else {
        visit.Joined(path, d, value);
      }
      return;
    case ValueKind::kShared: {
      // An empty payload renders as zero sizes (the walk is given no value).
      const void* p = value ? d.pointee(value) : nullptr;
      if (d.element->kind == ValueKind::kSequence) {
        visit.Size(path + ".size", p ? d.element->length(p) : 0);
      } else {
        WalkCsv(*d.element, p, path, true, visit);
      }
      return;
    }
    default:
      visit.Scalar(path, d, value);
      return;
  }
}

struct CsvNames {
  std::vector<std::string>& out;
  void Stamp(const std::string& n, const Header*) { out.push_back(n); }
  void Seq(const std::string& n, const Header*) { out.push_back(n); }
  void Frame(const std::string& n, const Header*) { out.push_back(n); }
  void Size(const std::string& n, std::size_t) { out.push_back(n); }
  void Joined(const std::string& n, const Desc&, const void*) { out.push_back(n); }
  void Scalar(const std::string& n, const Desc&, const void*) { out.push_back(n); }
};

struct CsvCells {
  std::string& row;
  bool first = true;
  void Sep() {
    if (!first) row += ',';
    first = false;
  }
  void Stamp(const std::string&, const Header* h) {
    Sep();
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9f", h ? ToSeconds(h->stamp_ns) : 0.0);
    row += buf;
  }
  void Seq(const std::string&, const Header* h) {
    Sep();
    row += std::to_string(h ? h->seq : 0);
  }
  void Frame(const std::string&, const Header* h) {
    Sep();
    AppendQuoted(row, h ? std::string_view(h->frame_id) : std::string_view());
  }
  void Size(const std::string&, std::size_t n) {
    Sep();
    row += std::to_string(n);
  }
  void Joined(const std::string&, const Desc& d, const void* v) {
    Sep();
    std::string joined;
    if (v) AppendFlat(joined, d, v);
    AppendQuoted(row, joined);
  }
  void Scalar(const std::string&, const Desc& d, const void* v) {
    Sep();
    if (v == nullptr) return;
    if (d.kind == ValueKind::kString) {
      AppendQuoted(row, *static_cast<const std::string*>(v));
    } else if (d.kind == ValueKind::kEnum) {
      const std::string_view name = EnumName(d, v);
      if (name.empty()) {
        row += std::to_string(Load<std::uint8_t>(v));
      } else {
        AppendQuoted(row, name);
      }
    } else {
      AppendScalar(row, d.kind, v);
    }
  }
};

// --- JSON ----------------------------------------------------------------------------------------

using Json = nlohmann::ordered_json;

std::string Base64(const std::uint8_t* p, std::size_t n) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string s;
  s.reserve((n + 2) / 3 * 4);
  for (std::size_t i = 0; i < n; i += 3) {
    const std::uint32_t b = (std::uint32_t{p[i]} << 16) | (i + 1 < n ? std::uint32_t{p[i + 1]} << 8 : 0) |
                            (i + 2 < n ? std::uint32_t{p[i + 2]} : 0);
    s += kAlphabet[(b >> 18) & 63];
    s += kAlphabet[(b >> 12) & 63];
    s += i + 1 < n ? kAlphabet[(b >> 6) & 63] : '=';
    s += i + 2 < n ? kAlphabet[b & 63] : '=';
  }
  return s;
}

Json ToJson(const Desc& d, const void* v, const JsonOptions& o, bool in_payload) {
  switch (d.kind) {
    case ValueKind::kBool:
      return *static_cast<const bool*>(v);
    case ValueKind::kInt8:
      return Load<std::int8_t>(v);
    case ValueKind::kUInt8:
      return Load<std::uint8_t>(v);
    case ValueKind::kInt16:
      return Load<std::int16_t>(v);
    case ValueKind::kUInt16:
      return Load<std::uint16_t>(v);
    case ValueKind::kInt32:
      return Load<std::int32_t>(v);
    case ValueKind::kUInt32:
      return Load<std::uint32_t>(v);
    case ValueKind::kInt64:
      return Load<std::int64_t>(v);
    case ValueKind::kUInt64:
      return Load<std::uint64_t>(v);
    case ValueKind::kFloat32:
    case ValueKind::kFloat64: {
      const double x = ScalarValue(d.kind, v);
      return std::isfinite(x) ? Json(x) : Json(nullptr);
    }
    case ValueKind::kString:
      return *static_cast<const std::string*>(v);
    case ValueKind::kEnum: {
      const std::string_view name = EnumName(d, v);
      return name.empty() ? Json(Load<std::uint8_t>(v)) : Json(std::string(name));
    }
    case ValueKind::kArray: {
      if (d.component_names != nullptr) {
        Json j = Json::object();
        for (std::size_t i = 0; i < d.count; ++i) {
          j[d.component_names[i]] = ToJson(*d.element, d.element_at(Mut(v), i), o, in_payload);
        }
        return j;
      }
      Json j = Json::array();
      for (std::size_t i = 0; i < d.count; ++i) j.push_back(ToJson(*d.element, d.element_at(Mut(v), i), o, in_payload));
      return j;
    }
    case ValueKind::kSequence: {
      const std::size_t n = d.length(v);
      if (in_payload && !o.payloads) return Json{{"size", n}};
      if (in_payload && d.element->kind == ValueKind::kUInt8) {
        return Base64(n ? static_cast<const std::uint8_t*>(d.element_at(Mut(v), 0)) : nullptr, n);
      }
      Json j = Json::array();
      for (std::size_t i = 0; i < n; ++i) j.push_back(ToJson(*d.element, d.element_at(Mut(v), i), o, in_payload));
      return j;
    }
    case ValueKind::kShared: {
      const void* p = d.pointee(v);
      if (p == nullptr) return nullptr;
      return ToJson(*d.element, p, o, true);
    }
    case ValueKind::kStruct: {
      Json j = Json::object();
      for (std::size_t i = 0; i < d.field_count; ++i) {
        j[d.fields[i].name] = ToJson(*d.fields[i].type, d.fields[i].get(Mut(v)), o, in_payload);
      }
      return j;
    }
  }
  return nullptr;
}

// --- finiteness ----------------------------------------------------------------------------------

/// Index of the first non-finite value among x[0..n): F's bits as U, a value whose exponent bits
/// are all set is an infinity or a NaN. In blocks of 64 without an early exit, which the compiler
/// vectorises (a received 100k-point cloud has 600k floats to look at), then the one bad block
/// again one by one.
template <class F, class U, U kExponent>
std::size_t FirstBadOf(const F* x, std::size_t n) {
  constexpr std::size_t kBlock = 64;
  std::size_t i = 0;
  for (; i + kBlock <= n; i += kBlock) {
    U bits[kBlock];
    std::memcpy(bits, x + i, sizeof bits);
    U bad = 0;
    for (std::size_t j = 0; j < kBlock; ++j) bad |= static_cast<U>((bits[j] & kExponent) == kExponent);
    if (bad != 0) break;
  }
  for (; i < n; ++i) {
    if (!std::isfinite(x[i])) return i;
  }
  return n;
}

/// Index of the first non-finite scalar among n contiguous ones of kind k, or n.
std::size_t FirstBad(ValueKind k, const void* p, std::size_t n) {
  if (k == ValueKind::kFloat64) {
    return FirstBadOf<double, std::uint64_t, 0x7ff0000000000000ULL>(static_cast<const double*>(p), n);
  }
  if (k == ValueKind::kFloat32) return FirstBadOf<float, std::uint32_t, 0x7f800000U>(static_cast<const float*>(p), n);
  return n;
}

std::string Describe(double x) { return std::isnan(x) ? "NaN" : (x > 0 ? "inf" : "-inf"); }

bool HasFloats(const Desc& d) {
  switch (d.kind) {
    case ValueKind::kFloat32:
    case ValueKind::kFloat64:
      return true;
    case ValueKind::kArray:
    case ValueKind::kSequence:
    case ValueKind::kShared:
      return HasFloats(*d.element);
    case ValueKind::kStruct:
      for (std::size_t i = 0; i < d.field_count; ++i) {
        if (HasFloats(*d.fields[i].type)) return true;
      }
      return false;
    default:
      return false;
  }
}

/// Appends "path is NaN" for the first non-finite scalar under `v`; true when found.
// Whether any floating-point field is NaN or infinite, naming nothing: allocation-free, so a reader
// can check every sample it takes on the tick (FindNonFinite then names the field).
bool AnyNonFinite(const Desc& d, const void* v) {
  if (!HasFloats(d)) return false;
  switch (d.kind) {
    case ValueKind::kFloat32:
    case ValueKind::kFloat64:
      return !std::isfinite(ScalarValue(d.kind, v));
    case ValueKind::kArray:
      for (std::size_t i = 0; i < d.count; ++i) {
        if (AnyNonFinite(*d.element, d.element_at(Mut(v), i))) return true;
      }
      return false;
    case ValueKind::kSequence: {
      const std::size_t n = d.length(v);
      const Desc& e = *d.element;
      if (n > 0 && e.flat_count > 0)
        return FirstBad(e.flat_kind, d.element_at(Mut(v), 0), n * e.flat_count) != n * e.flat_count;
      for (std::size_t i = 0; i < n; ++i) {
        if (AnyNonFinite(e, d.element_at(Mut(v), i))) return true;
      }
      return false;
    }
    case ValueKind::kShared: {
      const void* p = d.pointee(v);
      return p != nullptr && AnyNonFinite(*d.element, p);
    }
    case ValueKind::kStruct:
      for (std::size_t i = 0; i < d.field_count; ++i) {
        if (AnyNonFinite(*d.fields[i].type, d.fields[i].get(Mut(v)))) return true;
      }
      return false;
    default:
      return false;
  }
}

bool FindNonFinite(const Desc& d, const void* v, const std::string& path, std::string& found) {
  if (!HasFloats(d)) return false;
  switch (d.kind) {
    case ValueKind::kFloat32:
    case ValueKind::kFloat64: {
      const double x = ScalarValue(d.kind, v);
      if (std::isfinite(x)) return false;
      found = path + " is " + Describe(x);
      return true;
    }
    case ValueKind::kArray:
      for (std::size_t i = 0; i < d.count; ++i) {
        if (FindNonFinite(*d.element, d.element_at(Mut(v), i), Component(d, path, i), found)) return true;
      }
      return false;
    case ValueKind::kSequence: {
      const std::size_t n = d.length(v);
      const Desc& e = *d.element;
      if (n > 0 && e.flat_count > 0) {
        // One contiguous run of scalars: scan it directly, then name the element.
        const std::size_t bad = FirstBad(e.flat_kind, d.element_at(Mut(v), 0), n * e.flat_count);
        if (bad == n * e.flat_count) return false;
        const std::size_t i = bad / e.flat_count;
        return FindNonFinite(e, d.element_at(Mut(v), i), path + "[" + std::to_string(i) + "]", found);
      }
      for (std::size_t i = 0; i < n; ++i) {
        if (FindNonFinite(e, d.element_at(Mut(v), i), path + "[" + std::to_string(i) + "]", found)) return true;
      }
      return false;
    }
    case ValueKind::kShared: {
      const void* p = d.pointee(v);
      return p != nullptr && FindNonFinite(*d.element, p, path, found);
    }
    case ValueKind::kStruct:
      for (std::size_t i = 0; i < d.field_count; ++i) {
        if (FindNonFinite(*d.fields[i].type, d.fields[i].get(Mut(v)), Join(path, d.fields[i].name), found)) return true;
      }
      return false;
    default:
      return false;
  }
}

// --- equality ------------------------------------------------------------------------------------

bool EqualValues(const Desc& d, const void* a, const void* b) {
  switch (d.kind) {
    case ValueKind::kFloat32:
      return Load<float>(a) == Load<float>(b);
    case ValueKind::kFloat64:
      return Load<double>(a) == Load<double>(b);
    case ValueKind::kString:
      return *static_cast<const std::string*>(a) == *static_cast<const std::string*>(b);
    case ValueKind::kArray:
      for (std::size_t i = 0; i < d.count; ++i) {
        if (!EqualValues(*d.element, d.element_at(Mut(a), i), d.element_at(Mut(b), i))) return false;
      }
      return true;
    case ValueKind::kSequence: {
      const std::size_t n = d.length(a);
      if (n != d.length(b)) return false;
      if (n > 0 && d.element->flat_count > 0) {
        // One contiguous run of scalars each: integers bytewise, floating point by == (NaN != NaN).
        const void* pa = d.element_at(Mut(a), 0);
        const void* pb = d.element_at(Mut(b), 0);
        const std::size_t m = n * d.element->flat_count;
        if (d.element->flat_kind == ValueKind::kFloat64) {
          return std::equal(static_cast<const double*>(pa), static_cast<const double*>(pa) + m,
                            static_cast<const double*>(pb));
        }
        if (d.element->flat_kind == ValueKind::kFloat32) {
          return std::equal(static_cast<const float*>(pa), static_cast<const float*>(pa) + m,
                            static_cast<const float*>(pb));
        }
        if (d.element->flat_kind != ValueKind::kBool) return std::memcmp(pa, pb, n * d.element->size) == 0;
      }
      for (std::size_t i = 0; i < n; ++i) {
        if (!EqualValues(*d.element, d.element_at(Mut(a), i), d.element_at(Mut(b), i))) return false;
      }
      return true;
    }
    case ValueKind::kShared: {
      // No payload reads as an empty one (Image::empty(), a cloud of size() 0).
      const void* pa = d.pointee(a);
      const void* pb = d.pointee(b);
      if (pa == pb) return true;
      return EqualValues(*d.element, pa ? pa : d.empty_pointee(), pb ? pb : d.empty_pointee());
    }
    case ValueKind::kStruct:
      for (std::size_t i = 0; i < d.field_count; ++i) {
        const FieldDescription& f = d.fields[i];
        if (!EqualValues(*f.type, f.get(Mut(a)), f.get(Mut(b)))) return false;
      }
      return true;
    case ValueKind::kBool:
      return *static_cast<const bool*>(a) == *static_cast<const bool*>(b);
    default:
      return std::memcmp(a, b, d.size) == 0;  // integers and enums
  }
}

// --- samples -------------------------------------------------------------------------------------

constexpr std::size_t kSampleSequence = 6;   ///< elements of every sequence of a message
constexpr std::size_t kSamplePayload = 256;  ///< elements of every sequence of a shared payload

struct Sampler {
  std::uint64_t k;
  TimeNs now;
  std::size_t leaf = 0;  ///< running index of scalars, so fields differ from each other

  double Wave() {
    const double i = static_cast<double>(leaf++);
    return 0.05 + 0.01 * std::sin(static_cast<double>(k) / (30.0 + 7.0 * i) + i);
  }

  template <class S>
  static void Store(void* p, S s) {
    std::memcpy(p, &s, sizeof s);
  }

  void Fill(const Desc& d, void* v, std::string_view name, std::size_t length) {
    switch (d.kind) {
      case ValueKind::kBool:
        *static_cast<bool*>(v) = ((k / 100) + leaf++) % 2 == 1;
        return;
      case ValueKind::kInt8:
        Store<std::int8_t>(v, 2);
        ++leaf;
        return;
      case ValueKind::kUInt8:
        Store<std::uint8_t>(v, static_cast<std::uint8_t>(64 + leaf++ % 128));
        return;
      case ValueKind::kInt16:
        Store<std::int16_t>(v, 4);
        ++leaf;
        return;
      case ValueKind::kUInt16:
        Store<std::uint16_t>(v, 4);
        ++leaf;
        return;
      case ValueKind::kInt32:
        Store<std::int32_t>(v, static_cast<std::int32_t>(leaf++ % 64));
        return;
      case ValueKind::kUInt32:
        Store<std::uint32_t>(v, 4);
        ++leaf;
        return;
      case ValueKind::kInt64:
        Store<std::int64_t>(v, 4);
        ++leaf;
        return;
      case ValueKind::kUInt64:
        Store<std::uint64_t>(v, k + 1);
        ++leaf;
        return;
      case ValueKind::kFloat32:
        Store<float>(v, static_cast<float>(Wave()));
        return;
      case ValueKind::kFloat64:
        Store<double>(v, Wave());
        return;
      case ValueKind::kString: {
        auto& s = *static_cast<std::string*>(v);
        if (s != name) s.assign(name);
        return;
      }
      case ValueKind::kEnum:
        Store<std::uint8_t>(v, d.enumerator_count > 1 ? 1 : 0);
        return;
      case ValueKind::kArray:
        if (d.unit_quaternion) {
          const double half = 0.5 * 0.2 * std::sin(static_cast<double>(k) / 50.0);  // about z
          const double c[4] = {0.0, 0.0, std::sin(half), std::cos(half)};
          for (std::size_t i = 0; i < 4; ++i) {
            void* e = d.element_at(v, i);
            if (d.element->kind == ValueKind::kFloat32) {
              Store<float>(e, static_cast<float>(c[i]));
            } else {
              Store<double>(e, c[i]);
            }
          }
          return;
        }
        for (std::size_t i = 0; i < d.count; ++i) Fill(*d.element, d.element_at(v, i), name, length);
        return;
      case ValueKind::kSequence: {
        if (d.length(v) != length) d.resize(v, length);
        for (std::size_t i = 0; i < length; ++i) {
          Fill(*d.element, d.element_at(v, i), std::string(name) + std::to_string(i), length);
        }
        return;
      }
      case ValueKind::kShared:
        // Payloads are immutable and shared: filled once, then reused by every later sample.
        if (d.pointee(v) == nullptr) Fill(*d.element, d.reset(v), name, kSamplePayload);
        return;
      case ValueKind::kStruct:
        if (d.is_header) {  // by the header's contract rather than generically
          auto& h = *static_cast<Header*>(v);
          h.stamp_ns = now;
          h.seq = k + 1;
          if (h.frame_id.empty()) h.frame_id = "world";
          return;
        }
        for (std::size_t i = 0; i < d.field_count; ++i) {
          Fill(*d.fields[i].type, d.fields[i].get(v), d.fields[i].name, length);
        }
        return;
    }
  }
};

template <class... T>
std::vector<const TypeOps*> Collect(TypeList<T...>) {
  return {&TypeOpsOf<T>()...};
}

}  // namespace

bool CsvColumns(const TypeOps& type, std::vector<std::string>& columns) {
  if (type.description == nullptr) return false;
  columns.clear();
  CsvNames names{columns};
  WalkCsv(*type.description, nullptr, "", false, names);
  return true;
}

bool AppendCsvRow(const TypeOps& type, const void* value, std::string& row) {
  if (type.description == nullptr) return false;
  CsvCells cells{row};
  WalkCsv(*type.description, value, "", false, cells);
  return true;
}

bool AppendJson(const TypeOps& type, const void* value, std::string& out, const JsonOptions& options) {
  if (type.description == nullptr) return false;
  out += ToJson(*type.description, value, options, false).dump(options.indent);
  return true;
}

std::string FirstNonFinite(const TypeOps& type, const void* value) {
  if (type.description == nullptr || !AnyNonFinite(*type.description, value)) return "";
  std::string found;
  std::string_view name = type.name;
  if (const auto dot = name.rfind('.'); dot != std::string_view::npos) name.remove_prefix(dot + 1);
  FindNonFinite(*type.description, value, std::string(name), found);
  return found;
}

bool AllFinite(const TypeOps& type, const void* value) {
  return type.description == nullptr || !AnyNonFinite(*type.description, value);
}

bool Equal(const TypeOps& type, const void* a, const void* b) {
  return type.description != nullptr && EqualValues(*type.description, a, b);
}

bool FillSample(const TypeOps& type, void* value, std::uint64_t k, TimeNs now) {
  if (type.description == nullptr) return false;
  Sampler sampler{k, now};
  sampler.Fill(*type.description, value, "", kSampleSequence);
  return true;
}

const std::vector<const TypeOps*>& StandardTypes() {
  static const std::vector<const TypeOps*> types = Collect(StandardTypeList{});
  return types;
}

std::vector<std::string> StandardTypeNames() {
  std::vector<std::string> names;
  for (const TypeOps* t : StandardTypes()) names.push_back(FullTypeName(t->name, t->version));
  return names;
}

const TypeOps* StandardTypeOps(std::string_view full_name) {
  for (const TypeOps* t : StandardTypes()) {
    if (FullTypeName(t->name, t->version) == full_name) return t;
  }
  return nullptr;
}

}  // namespace rsoi::msg
