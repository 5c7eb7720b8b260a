// Reading and validating phantom files (format "rsoi.phantom/1", manifests/phantoms/README.md).
// Every error reads "<file>: <json pointer>: expected <what>, got <value>".
#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "rsoi/phantom/phantom.hpp"

namespace rsoi::phantom {
namespace {

using nlohmann::json;
constexpr const char* kFormat = "rsoi.phantom/1";
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Got(const json* v) { return v == nullptr ? "nothing" : v->dump(); }

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& ptr, const std::string& expected, const json* got) const {
    throw std::runtime_error(file_ + ": " + (ptr.empty() ? "/" : ptr) + ": expected " + expected + ", got " + Got(got));
  }

  // An object whose keys are all in `allowed`.
  const json& Object(const json* v, const std::string& ptr, std::initializer_list<const char*> allowed) const {
    if (v == nullptr || !v->is_object()) Fail(ptr, "an object", v);
    for (const auto& [key, value] : v->items()) {
      bool known = false;
      std::string list;
      for (const char* a : allowed) {
        known = known || key == a;
        list += (list.empty() ? "" : ", ") + std::string(a);
      }
      if (!known)
        throw std::runtime_error(file_ + ": " + ptr + "/" + key + ": expected one of the keys " + list +
                                 ", got the unknown key \"" + key + "\"");
    }
    return *v;
  }

  static const json* Find(const json& obj, const char* key) {
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }

  // A number in [lo, hi] (or (lo, hi] when lo_open); `fallback` when absent, if given.
  double Number(const json& obj, const std::string& ptr, const char* key, double lo, double hi, bool lo_open = false,
                std::optional<double> fallback = std::nullopt) const {
    const json* v = Find(obj, key);
    const std::string p = ptr + "/" + key;
    if (v == nullptr && fallback) return *fallback;
    const std::string range =
        hi == kInf ? (lo_open ? "a number > " : "a number >= ") + Num(lo)
                   : std::string("a number in ") + (lo_open ? "(" : "[") + Num(lo) + ", " + Num(hi) + "]";
    if (v == nullptr || !v->is_number()) Fail(p, range, v);
    const double d = v->get<double>();
    if (!std::isfinite(d) || d < lo || (lo_open && d == lo) || d > hi) Fail(p, range, v);
    return d;
  }

  Eigen::VectorXd Array(const json& obj, const std::string& ptr, const char* key, int size, double lo, double hi,
                        std::optional<Eigen::VectorXd> fallback = std::nullopt) const {
    const json* v = Find(obj, key);
    const std::string p = ptr + "/" + key;
    if (v == nullptr && fallback) return *fallback;
    const std::string what = "an array of " + std::to_string(size) + " numbers in [" + Num(lo) + ", " + Num(hi) + "]";
    if (v == nullptr || !v->is_array() || v->size() != static_cast<std::size_t>(size)) Fail(p, what, v);
    Eigen::VectorXd out(size);
    for (int i = 0; i < size; ++i) {
      const json& e = (*v)[static_cast<std::size_t>(i)];
      if (!e.is_number() || !std::isfinite(e.get<double>()) || e.get<double>() < lo || e.get<double>() > hi) {
        Fail(p + "/" + std::to_string(i), "a number in [" + Num(lo) + ", " + Num(hi) + "]", &e);
      }
      out[i] = e.get<double>();
    }
    return out;
  }

  std::string String(const json& obj, const std::string& ptr, const char* key,
                     std::optional<std::string> fallback = std::nullopt) const {
    const json* v = Find(obj, key);
    if (v == nullptr && fallback) return *fallback;
    if (v == nullptr || !v->is_string()) Fail(ptr + "/" + key, "a string", v);
    return v->get<std::string>();
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

HuntCrossley ReadTissue(const Reader& r, const json& parent, const std::string& ptr, const char* key) {
  const std::string p = ptr + "/" + key;
  const json& o = r.Object(Reader::Find(parent, key), p, {"k", "lambda", "n"});
  return {r.Number(o, p, "k", 0.0, kInf, true), r.Number(o, p, "lambda", 0.0, kInf), r.Number(o, p, "n", 1.0, 3.0)};
}

Texture ReadTexture(const Reader& r, const json* v) {
  Texture t;
  if (v == nullptr) return t;
  const std::string p = "/texture";
  const json& o = r.Object(
      v, p, {"seed", "base_rgb", "contrast", "feature_m", "octaves", "spot_spacing_m", "spot_radius_m", "spot_rgb"});
  if (const json* s = Reader::Find(o, "seed")) {
    if (!s->is_number_unsigned()) r.Fail(p + "/seed", "an integer >= 0", s);
    t.seed = s->get<std::uint64_t>();
  }
  t.base_rgb = r.Array(o, p, "base_rgb", 3, 0.0, 1.0, Eigen::VectorXd(t.base_rgb));
  t.contrast = r.Number(o, p, "contrast", 0.0, 1.0, false, t.contrast);
  t.feature_m = r.Number(o, p, "feature_m", 0.0, kInf, true, t.feature_m);
  if (const json* s = Reader::Find(o, "octaves")) {
    // Compared as 64 bits: get<int>() wraps 4294967297 to 1, which would pass.
    if (!s->is_number_integer() || s->get<std::int64_t>() < 1 || s->get<std::int64_t>() > 8)
      r.Fail(p + "/octaves", "an integer in [1, 8]", s);
    t.octaves = static_cast<int>(s->get<std::int64_t>());
  }
  t.spot_spacing_m = r.Number(o, p, "spot_spacing_m", 0.0, kInf, false, t.spot_spacing_m);
  const double half = t.spot_spacing_m > 0.0 ? 0.5 * t.spot_spacing_m : kInf;
  t.spot_radius_m =
      r.Number(o, p, "spot_radius_m", 0.0, half, true, std::min(t.spot_radius_m, 0.25 * t.spot_spacing_m));
  t.spot_rgb = r.Array(o, p, "spot_rgb", 3, 0.0, 1.0, Eigen::VectorXd(t.spot_rgb));
  return t;
}

PhantomSpec ReadSpec(const Reader& r, const json& doc) {
  const json& top =
      r.Object(&doc, "", {"format", "name", "description", "footprint_m", "surface", "tissue", "lump", "texture"});
  if (r.String(top, "", "format") != kFormat)
    r.Fail("/format", std::string("\"") + kFormat + "\"", Reader::Find(top, "format"));
  PhantomSpec s;
  s.name = r.String(top, "", "name");
  s.description = r.String(top, "", "description", "");
  const Eigen::VectorXd fp = r.Array(top, "", "footprint_m", 2, 1e-3, 10.0);
  s.width_m = fp[0];
  s.depth_m = fp[1];

  const json& surf = r.Object(Reader::Find(top, "surface"), "/surface", {"base_m", "edge_m", "bumps"});
  s.base_m = r.Number(surf, "/surface", "base_m", 0.0, 1.0);
  s.edge_m = r.Number(surf, "/surface", "edge_m", 0.0, 0.5 * std::min(s.width_m, s.depth_m), false, 0.0);
  if (const json* bumps = Reader::Find(surf, "bumps")) {
    if (!bumps->is_array()) r.Fail("/surface/bumps", "an array of bumps", bumps);
    for (std::size_t i = 0; i < bumps->size(); ++i) {
      const std::string p = "/surface/bumps/" + std::to_string(i);
      const json& b = r.Object(&(*bumps)[i], p, {"center_m", "sigma_m", "height_m"});
      Bump bump;
      bump.center_m = r.Array(b, p, "center_m", 2, -10.0, 10.0);
      const Eigen::VectorXd sigma = r.Array(b, p, "sigma_m", 2, 1e-4, 10.0);
      bump.sigma_m = sigma;
      bump.height_m = r.Number(b, p, "height_m", -1.0, 1.0);
      s.bumps.push_back(bump);
    }
  }

  const json& tissue = r.Object(Reader::Find(top, "tissue"), "/tissue", {"soft", "lump"});
  s.soft = ReadTissue(r, tissue, "/tissue", "soft");
  s.lump = ReadTissue(r, tissue, "/tissue", "lump");

  const json& lump = r.Object(Reader::Find(top, "lump"), "/lump", {"center_m", "radius_m", "depth_m", "blend_m"});
  const Eigen::VectorXd c = r.Array(lump, "/lump", "center_m", 2, 0.0, 10.0);
  if (c[0] > s.width_m || c[1] > s.depth_m) {
    r.Fail("/lump/center_m",
           "a point [x, y] inside the footprint [0, " + Num(s.width_m) + "] x [0, " + Num(s.depth_m) + "]",
           Reader::Find(lump, "center_m"));
  }
  s.lump_center_m = c;
  s.lump_radius_m = r.Number(lump, "/lump", "radius_m", 0.0, kInf, true);
  s.lump_depth_m = r.Number(lump, "/lump", "depth_m", 0.0, kInf, true);
  s.lump_blend_m = r.Number(lump, "/lump", "blend_m", 0.0, kInf, false, s.lump_blend_m);
  s.texture = ReadTexture(r, Reader::Find(top, "texture"));
  return s;
}

}  // namespace

Phantom Phantom::FromSpec(PhantomSpec spec, const std::string& source) {
  Phantom p(std::move(spec));
  const Eigen::Vector2d c = p.spec_.lump_center_m;
  const double surface = p.Height(c.x(), c.y());
  if (p.spec_.lump_depth_m >= surface) {
    throw std::runtime_error(source +
                             ": /lump/depth_m: expected a number > 0 and below the surface height at /lump/center_m (" +
                             Num(surface) + " m), got " + Num(p.spec_.lump_depth_m));
  }
  if (p.height() <= 0.0) {
    throw std::runtime_error(source + ": /surface: expected a surface with some point above 0 m, got none");
  }
  return p;
}

Phantom Phantom::Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the phantom file");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(path + ": JSON syntax error: " + e.what());
  } catch (const json::exception& e) {  // a number too large for a double ("1e999")
    throw std::runtime_error(path + ": not a valid phantom: " + e.what());
  }
  const Reader reader(path);
  return FromSpec(ReadSpec(reader, doc), path);
}

}  // namespace rsoi::phantom
