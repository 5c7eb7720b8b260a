#include "schema/json_schema.hpp"

#include <fstream>
#include <set>
#include <sstream>

#include <fmt/ranges.h>
#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>

#include "common/limits.hpp"
#include "common/text.hpp"

namespace rsoi::framework {

using nlohmann::json;

// ---- syntax ---------------------------------------------------------------------------------

namespace {

void LineColumn(std::string_view text, std::size_t byte, int& line, int& column) {
  line = 1;
  column = 1;
  const std::size_t end = std::min(byte, text.size());
  for (std::size_t i = 0; i + 1 < end; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
}

std::string SyntaxMessage(std::string_view text, const json::parse_error& e) {
  std::string what = e.what();
  // nlohmann: "[json.exception.parse_error.101] parse error at line 3, column 5: syntax error
  // while parsing object key - unexpected '}'; expected string literal"
  std::string detail = what;
  if (auto p = what.find(": syntax error while parsing "); p != std::string::npos) {
    detail = what.substr(p + 2);
    const std::string prefix = "syntax error while parsing ";
    std::string rest = detail.substr(prefix.size());
    const auto dash = rest.find(" - ");
    if (dash != std::string::npos) {
      detail = rest.substr(dash + 3) + " (while parsing " + rest.substr(0, dash) + ")";
    }
  } else if (auto q = what.find("]: "); q != std::string::npos) {
    detail = what.substr(q + 3);
  } else if (auto r = what.rfind(": "); r != std::string::npos) {
    detail = what.substr(r + 2);
  }
  const std::size_t pos = std::min<std::size_t>(e.byte, text.size());
  // Say what the mistake is, in the words of the person who made it.
  const char at = pos >= 1 ? text[pos - 1] : '\0';
  if (what.find("invalid literal") != std::string::npos || what.find("invalid string") != std::string::npos) {
    if (at == '/' || (pos >= 2 && text[pos - 2] == '/')) return "invalid JSON: JSON does not allow comments";
    if (at == '\'') return "invalid JSON: strings and keys take double quotes (\"), not single quotes";
    if (what.find("object key") != std::string::npos) return "invalid JSON: object keys must be double-quoted strings";
  }
  std::string message = "invalid JSON: " + detail;
  const bool value_start =
      what.find("unexpected string literal") != std::string::npos || what.find("unexpected '{'") != std::string::npos ||
      what.find("unexpected '['") != std::string::npos || what.find("unexpected number literal") != std::string::npos;
  if (value_start &&
      (what.find("expected '}'") != std::string::npos || what.find("expected ']'") != std::string::npos)) {
    message += "; is a ',' missing before it?";
  }
  // The mistake users make most: a comma before a closing bracket.
  if (pos >= 1) {
    const char closing = text[pos - 1];
    if (closing == '}' || closing == ']') {
      std::size_t i = pos - 1;
      while (i > 0 && std::isspace(static_cast<unsigned char>(text[i - 1]))) --i;
      if (i > 0 && text[i - 1] == ',')
        message += "; remove the trailing comma before '" + std::string(1, closing) + "'";
    }
  }
  if (e.byte > text.size()) message += "; the document ends early (an unclosed bracket or string?)";
  return message;
}

/// Follows a SAX parse to know the JSON pointer of the value being read, so that a number that
/// overflows a double (nlohmann throws out_of_range 406 for "1e999", with no position) can be
/// reported where it is; and stops at the first value beyond the document limits
/// (common/limits.hpp: nesting depth, string and key bytes), saying which and where.
class PointerTracker final : public nlohmann::json_sax<json> {
 public:
  /// Why the parse stopped at a limit ("" when it did not); Pointer() is where.
  const std::string& limit_problem() const { return limit_problem_; }
  std::string Pointer() const {
    std::string p;
    for (const auto& f : frames_) p += "/" + (f.array ? std::to_string(f.index) : PointerToken(f.key));
    return p;
  }
  bool null() override { return Value(); }
  bool boolean(bool) override { return Value(); }
  bool number_integer(number_integer_t) override { return Value(); }
  bool number_unsigned(number_unsigned_t) override { return Value(); }
  bool number_float(number_float_t, const string_t&) override { return Value(); }
  bool string(string_t& v) override { return Length(v, "string") && Value(); }
  bool binary(binary_t&) override { return Value(); }
  bool start_object(std::size_t) override {
    if (!Depth()) return false;
    frames_.push_back({false, 0, ""});
    return true;
  }
  bool key(string_t& k) override {
    if (!Length(k, "key")) {
      frames_.pop_back();  // where: the object with the key
      return false;
    }
    frames_.back().key = k;
    return true;
  }
  bool end_object() override { return End(); }
  bool start_array(std::size_t) override {
    if (!Depth()) return false;
    frames_.push_back({true, 0, ""});
    return true;
  }
  bool end_array() override { return End(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }

 private:
  struct Frame {
    bool array;
    std::size_t index;
    std::string key;
  };
  bool Value() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
    return true;
  }
  bool End() {
    frames_.pop_back();
    return Value();
  }
  bool Depth() {
    if (frames_.size() < kMaxJsonDepth) return true;
    limit_problem_ =
        fmt::format("arrays and objects nested more than {} deep, over the limit (kMaxJsonDepth in {}; raise it there)",
                    kMaxJsonDepth, kLimitsFile);
    return false;
  }
  bool Length(const std::string& v, const char* what) {
    if (v.size() <= kMaxJsonStringBytes) return true;
    limit_problem_ = fmt::format("a {} of {} bytes, over the limit of {} (kMaxJsonStringBytes in {}; raise it there)",
                                 what, v.size(), kMaxJsonStringBytes, kLimitsFile);
    return false;
  }
  std::vector<Frame> frames_;
  std::string limit_problem_;
};

}  // namespace

std::optional<json> ParseJson(std::string_view text, const std::string& file, Diagnostics& out) {
  if (text.size() > kMaxJsonDocumentBytes) {
    out.push_back(Error(file, "",
                        fmt::format("the document is {} bytes, over the limit of {} (kMaxJsonDocumentBytes in {}; "
                                    "raise it there)",
                                    text.size(), kMaxJsonDocumentBytes, kLimitsFile)));
    return std::nullopt;
  }
  // The limits first, with a SAX pass that builds nothing: a document nested 100000 deep would
  // otherwise reach the recursive code after the parser (schema validation, copies, messages).
  PointerTracker limits;
  try {
    (void)json::sax_parse(text, &limits);
  } catch (const json::exception&) {
    // a number beyond a double: json::parse below reports it
  }
  if (!limits.limit_problem().empty()) {
    out.push_back(Error(file, limits.Pointer(), limits.limit_problem()));
    return std::nullopt;
  }
  try {
    return json::parse(text);
  } catch (const json::out_of_range& e) {
    // A number beyond a double ("duration": 1e999): where it is, and what would do instead.
    PointerTracker where;
    try {
      (void)json::sax_parse(text, &where);
    } catch (const json::exception&) {
      // the same overflow, met where `where` stands
    }
    std::string literal;
    const std::string what = e.what();
    if (const auto q = what.find('\''); q != std::string::npos)
      literal = what.substr(q + 1, what.find('\'', q + 1) - q - 1);
    out.push_back(Error(file, where.Pointer(),
                        "the number " + (literal.empty() ? std::string("here") : literal) +
                            " is too large for a double (at most about 1.8e308); write a finite number"));
    return std::nullopt;
  } catch (const json::parse_error& e) {
    Diagnostic d = Error(file, "", SyntaxMessage(text, e));
    LineColumn(text, e.byte, d.line, d.column);
    if (text.empty()) {
      d.line = 0;
      d.message = "invalid JSON: the file is empty";
    }
    out.push_back(std::move(d));
    return std::nullopt;
  }
}

std::optional<json> ReadJsonFile(const std::filesystem::path& path, const std::string& file, Diagnostics& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    out.push_back(Error(file, "", std::filesystem::exists(path) ? "cannot read the file" : "no such file"));
    return std::nullopt;
  }
  // Not read at all when over the document limit (ParseJson says so for text it is given).
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (!ec && bytes > kMaxJsonDocumentBytes) {
    out.push_back(Error(file, "",
                        fmt::format("the file is {} bytes, over the limit of {} (kMaxJsonDocumentBytes in {}; raise "
                                    "it there)",
                                    bytes, kMaxJsonDocumentBytes, kLimitsFile)));
    return std::nullopt;
  }
  std::ostringstream buf;
  buf << in.rdbuf();
  return ParseJson(buf.str(), file, out);
}

// ---- values -----------------------------------------------------------------------------------

std::string DescribeValue(const json& v) {
  switch (v.type()) {
    case json::value_t::object:
      return "an object";
    case json::value_t::array:
      return "an array";
    case json::value_t::null:
      return "null";
    default: {
      std::string s = v.dump();
      return s.size() > 48 ? s.substr(0, 45) + "..." : s;
    }
  }
}

namespace {

std::string TypePhrase(const std::string& t) {
  if (t == "integer") return "an integer";
  if (t == "number") return "a number";
  if (t == "string") return "a string";
  if (t == "boolean") return "true or false";
  if (t == "object") return "an object";
  if (t == "array") return "an array";
  if (t == "null") return "null";
  return t;
}

bool HasType(const json& v, const std::string& t) {
  if (t == "integer")
    return v.is_number_integer() ||
           (v.is_number_float() && v.get<double>() == static_cast<double>(static_cast<long long>(v.get<double>())));
  if (t == "number") return v.is_number();
  if (t == "string") return v.is_string();
  if (t == "boolean") return v.is_boolean();
  if (t == "object") return v.is_object();
  if (t == "array") return v.is_array();
  if (t == "null") return v.is_null();
  return true;
}

const json* Resolve(const json& root, const json* s) {
  for (int guard = 0; s != nullptr && s->is_object() && s->contains("$ref") && guard < 16; ++guard) {
    const std::string ref = s->at("$ref").get<std::string>();
    if (!ref.starts_with("#")) return nullptr;
    try {
      s = &root.at(json::json_pointer(ref.substr(1)));
    } catch (const json::exception&) {
      return nullptr;
    }
  }
  return s;
}

const json* ChildSchema(const json& root, const json* s, const std::string& token) {
  s = Resolve(root, s);
  if (s == nullptr || !s->is_object()) return nullptr;
  if (auto p = s->find("properties"); p != s->end() && p->contains(token)) return Resolve(root, &p->at(token));
  if (auto it = s->find("items"); it != s->end() && it->is_object()) return Resolve(root, &*it);
  if (auto a = s->find("additionalProperties"); a != s->end() && a->is_object()) return Resolve(root, &*a);
  return nullptr;
}

std::string Expected(const json& s, const std::string& fallback) {
  if (auto x = s.find("x-expected"); x != s.end() && x->is_string()) return x->get<std::string>();
  return fallback;
}

std::vector<std::string> TypesOf(const json& s) {
  std::vector<std::string> types;
  if (auto t = s.find("type"); t != s.end()) {
    if (t->is_string()) types.push_back(t->get<std::string>());
    if (t->is_array()) {
      for (const auto& x : *t) types.push_back(x.get<std::string>());
    }
  }
  return types;
}

std::string Number(const json& n) { return n.dump(); }

/// Explains why `v` at `pointer` fails the keywords of `s` that apply to it directly.
void Explain(const json& v, const json& s, const std::string& file, const std::string& pointer, Diagnostics& out) {
  const std::size_t before = out.size();
  auto add = [&](const std::string& p, const std::string& m) { out.push_back(Error(file, p, m)); };

  const auto types = TypesOf(s);
  if (!types.empty()) {
    bool ok = false;
    for (const auto& t : types) ok = ok || HasType(v, t);
    if (!ok) {
      std::string phrase;
      for (std::size_t i = 0; i < types.size(); ++i) phrase += (i ? " or " : "") + TypePhrase(types[i]);
      if (auto x = s.find("x-expected"); x != s.end() && x->is_string()) phrase += " (" + x->get<std::string>() + ")";
      add(pointer, "expected " + phrase + ", got " + DescribeValue(v));
      return;
    }
  }
  if (auto e = s.find("enum"); e != s.end() && e->is_array()) {
    bool found = false;
    std::vector<std::string> names;
    std::vector<std::string> shown;
    for (const auto& x : *e) {
      found = found || x == v;
      if (x.is_string()) names.push_back(x.get<std::string>());
      shown.push_back(x.dump());
    }
    const std::string listed = fmt::format("{}", fmt::join(shown, ", "));
    if (!found) {
      std::string m = e->size() == 1 ? "expected " + listed : "expected one of " + listed;
      m += ", got " + DescribeValue(v);
      if (v.is_string()) m += DidYouMean(v.get<std::string>(), names);
      add(pointer, m);
    }
  }
  if (auto c = s.find("const"); c != s.end() && *c != v) {
    add(pointer, "expected " + c->dump() + ", got " + DescribeValue(v));
  }
  if (v.is_object()) {
    if (auto r = s.find("required"); r != s.end()) {
      for (const auto& key : *r) {
        if (!v.contains(key.get<std::string>())) add(pointer, "missing required key " + Quote(key.get<std::string>()));
      }
    }
    auto props = s.find("properties");
    auto extra = s.find("additionalProperties");
    if (extra != s.end() && extra->is_boolean() && !extra->get<bool>()) {
      std::vector<std::string> allowed;
      if (props != s.end()) {
        for (const auto& item : props->items()) allowed.push_back(item.key());
      }
      for (const auto& item : v.items()) {
        if (props != s.end() && props->contains(item.key())) continue;
        add(pointer + "/" + PointerToken(item.key()), "unknown key " + Quote(item.key()) + "; expected one of " +
                                                          QuotedList(allowed) + DidYouMean(item.key(), allowed));
      }
    }
    if (auto mn = s.find("minProperties"); mn != s.end() && v.size() < mn->get<std::size_t>()) {
      add(pointer, "expected " + Expected(s, "at least " + Number(*mn) + " key(s)") + ", got " +
                       (v.empty() ? std::string("an empty object") : DescribeValue(v)));
    }
    if (auto mx = s.find("maxProperties"); mx != s.end() && v.size() > mx->get<std::size_t>()) {
      std::vector<std::string> keys;
      for (const auto& item : v.items()) keys.push_back(item.key());
      add(pointer, "expected " + Expected(s, "at most " + Number(*mx) + " key(s)") + ", got " + QuotedList(keys));
    }
  }
  if (v.is_number()) {
    const double x = v.get<double>();
    auto bound = [&](const char* kw, const char* op, bool fails) {
      if (auto b = s.find(kw); b != s.end() && b->is_number() && fails) {
        add(pointer, "expected a number " + std::string(op) + " " + Number(*b) + ", got " + Number(v));
      }
    };
    auto num = [&](const char* kw) {
      auto b = s.find(kw);
      return b != s.end() && b->is_number() ? b->get<double>() : 0.0;
    };
    bound("minimum", ">=", x < num("minimum"));
    bound("exclusiveMinimum", ">", x <= num("exclusiveMinimum"));
    bound("maximum", "<=", x > num("maximum"));
    bound("exclusiveMaximum", "<", x >= num("exclusiveMaximum"));
  }
  if (v.is_string()) {
    const auto len = v.get<std::string>().size();
    if (auto mn = s.find("minLength"); mn != s.end() && len < mn->get<std::size_t>()) {
      add(pointer, mn->get<std::size_t>() == 1
                       ? "expected a non-empty string"
                       : "expected at least " + Number(*mn) + " characters, got " + DescribeValue(v));
    }
    if (auto p = s.find("pattern"); p != s.end() && out.size() == before) {
      // Only reached when valijson flagged this value; the pattern is the remaining candidate.
      add(pointer,
          "expected " + Expected(s, "a string matching /" + p->get<std::string>() + "/") + ", got " + DescribeValue(v));
    }
  }
  if (v.is_array()) {
    if (auto mn = s.find("minItems"); mn != s.end() && v.size() < mn->get<std::size_t>()) {
      add(pointer,
          "expected " + Expected(s, "at least " + Number(*mn) + " item(s)") + ", got " + std::to_string(v.size()));
    }
    if (auto mx = s.find("maxItems"); mx != s.end() && v.size() > mx->get<std::size_t>()) {
      add(pointer,
          "expected " + Expected(s, "at most " + Number(*mx) + " item(s)") + ", got " + std::to_string(v.size()));
    }
  }
}

}  // namespace

/// Orders pointers as the document does: "/instances/2" before "/instances/10".
bool PointerLess(const std::string& a, const std::string& b) {
  std::size_t i = 0;
  std::size_t j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t ei = i;
      std::size_t ej = j;
      while (ei < a.size() && std::isdigit(static_cast<unsigned char>(a[ei]))) ++ei;
      while (ej < b.size() && std::isdigit(static_cast<unsigned char>(b[ej]))) ++ej;
      const auto na = std::stoull(a.substr(i, ei - i));
      const auto nb = std::stoull(b.substr(j, ej - j));
      if (na != nb) return na < nb;
      i = ei;
      j = ej;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

// ---- validation -----------------------------------------------------------------------------

SchemaValidator::SchemaValidator(json schema)
    : schema_(std::move(schema)), compiled_(std::make_unique<valijson::Schema>()) {
  try {
    valijson::SchemaParser parser;
    valijson::adapters::NlohmannJsonAdapter adapter(schema_);
    parser.populateSchema(adapter, *compiled_);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("not a usable JSON Schema: ") + e.what());
  }
}
SchemaValidator::~SchemaValidator() = default;
SchemaValidator::SchemaValidator(SchemaValidator&&) noexcept = default;
SchemaValidator& SchemaValidator::operator=(SchemaValidator&&) noexcept = default;

bool SchemaValidator::Validate(const json& doc, const std::string& file, const std::string& base_pointer,
                               Diagnostics& out) const {
  valijson::Validator validator;
  valijson::ValidationResults results;
  valijson::adapters::NlohmannJsonAdapter target(doc);
  if (validator.validate(*compiled_, target, &results)) return true;

  // valijson reports a failure at every level from the value up to the root; explain each
  // distinct location once, using valijson's own words only for a leaf nothing else explains.
  struct Site {
    std::vector<std::string> tokens;
    std::string description;
  };
  std::vector<Site> sites;
  valijson::ValidationResults::Error error;
  while (results.popError(error)) {
    Site site;
    for (const auto& c : error.context) {
      if (c == "<root>") continue;
      site.tokens.push_back(c.size() >= 2 && c.front() == '[' && c.back() == ']' ? c.substr(1, c.size() - 2) : c);
    }
    site.description = error.description;
    sites.push_back(std::move(site));
  }
  std::set<std::vector<std::string>> done;
  const std::size_t first = out.size();
  for (const auto& site : sites) {
    if (!done.insert(site.tokens).second) continue;
    bool leaf = true;
    for (const auto& other : sites) {
      if (other.tokens.size() > site.tokens.size() &&
          std::equal(site.tokens.begin(), site.tokens.end(), other.tokens.begin())) {
        leaf = false;
        break;
      }
    }
    const json* value = &doc;
    const json* sub = Resolve(schema_, &schema_);
    std::string pointer = base_pointer;
    for (const auto& t : site.tokens) {
      if (value->is_array()) {
        value = &value->at(std::stoul(t));
      } else if (value->is_object() && value->contains(t)) {
        value = &value->at(t);
      } else {
        value = nullptr;
        break;
      }
      pointer += "/" + PointerToken(t);
      sub = sub ? ChildSchema(schema_, sub, t) : nullptr;
    }
    if (value == nullptr) continue;
    const std::size_t before = out.size();
    if (sub != nullptr) Explain(*value, *sub, file, pointer, out);
    if (out.size() == before && leaf) out.push_back(Error(file, pointer, site.description));
  }
  // Keep the order of the document: valijson visits depth-first, parents last.
  // Keys ranked by the schema's "x-order" (documents are written in that order), then naturally.
  auto rank = [&](const std::string& pointer) -> std::size_t {
    const auto order = schema_.find("x-order");
    if (order == schema_.end() || pointer.size() <= base_pointer.size()) return 0;
    const std::string rest = pointer.substr(base_pointer.size() + 1);
    const std::string key = rest.substr(0, rest.find('/'));
    for (std::size_t i = 0; i < order->size(); ++i) {
      if ((*order)[i] == key) return i;
    }
    return order->size();
  };
  std::stable_sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
                   [&](const Diagnostic& a, const Diagnostic& b) {
                     const std::size_t ra = rank(a.pointer);
                     const std::size_t rb = rank(b.pointer);
                     return ra != rb ? ra < rb : PointerLess(a.pointer, b.pointer);
                   });
  out.erase(std::unique(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
                        [](const Diagnostic& a, const Diagnostic& b) {
                          return a.pointer == b.pointer && a.message == b.message;
                        }),
            out.end());
  if (out.size() == first) out.push_back(Error(file, base_pointer, "does not match its JSON Schema"));
  return false;
}

void ApplyDefaults(const json& schema, json& doc) {
  std::function<void(const json*, json&)> fill = [&](const json* s, json& node) {
    s = Resolve(schema, s);
    if (s == nullptr || !s->is_object() || !node.is_object()) return;
    auto props = s->find("properties");
    if (props == s->end()) return;
    for (const auto& item : props->items()) {
      const json* ps = Resolve(schema, &item.value());
      if (ps == nullptr) continue;
      if (!node.contains(item.key())) {
        if (auto d = ps->find("default"); d != ps->end()) node[item.key()] = *d;
      }
      if (node.contains(item.key())) fill(ps, node[item.key()]);
    }
  };
  fill(&schema, doc);
}

}  // namespace rsoi::framework
