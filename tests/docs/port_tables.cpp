// rsoi_port_tables: the port table of every plugin README is generated from its plugin.json, and
// checked against it.
//
//   rsoi_port_tables --check PLUGINS_DIR   parses each README's table; exit 1 naming every
//                                          plugin/port/field that disagrees with plugin.json
//   rsoi_port_tables --write PLUGINS_DIR   rewrites each README's table from plugin.json
//
// The table sits between kBegin and kEnd. --write replaces it there, or, the first time, the
// README's first table whose header starts with "| port |" (else it adds a "## Ports" section).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::string_view kBegin =
    "<!-- ports: generated from plugin.json by rsoi_port_tables --write (tests/docs); edit plugin.json -->";
constexpr std::string_view kEnd = "<!-- end ports -->";
constexpr std::string_view kHeader = "| port | direction | type | units | doc |";

struct Row {
  std::string port, direction, type, units, doc;
};

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream s(text);
  for (std::string line; std::getline(s, line);) lines.push_back(line);
  return lines;
}

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(' ');
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(' ') - b + 1);
}

// A cell's text as markdown: pipes escaped, code spans around names and types.
std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string Unescape(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '\\' && i + 1 < s.size() && s[i + 1] == '|') continue;
    out += s[i];
  }
  return out;
}

std::string Unquote(const std::string& s) {
  return s.size() >= 2 && s.front() == '`' && s.back() == '`' ? s.substr(1, s.size() - 2) : s;
}

std::vector<Row> FromPluginJson(const json& doc) {
  std::vector<Row> rows;
  for (const auto& p : doc.at("ports")) {
    Row r;
    r.port = p.at("name").get<std::string>();
    const bool input = p.at("direction").get<std::string>() == "input";
    r.direction = input ? (p.value("required", true) ? "input" : "input, optional") : "output";
    r.type = p.at("type").get<std::string>();
    r.units = p.value("units", "");
    r.doc = p.value("doc", "");
    rows.push_back(r);
  }
  return rows;
}

std::string Table(const std::vector<Row>& rows) {
  std::string t = std::string(kBegin) + "\n" + std::string(kHeader) + "\n|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    t += "| `" + r.port + "` | " + r.direction + " | `" + r.type + "` | " + Escape(r.units) + " | " + Escape(r.doc) +
         " |\n";
  }
  return t + std::string(kEnd);
}

// Cells of a table row, unescaped and trimmed ("| a | b \| c |" -> {"a", "b | c"}).
std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '|' && line[i - 1] != '\\') {
      cells.push_back(Trim(Unescape(cell)));
      cell.clear();
    } else {
      cell += line[i];
    }
  }
  return cells;
}

// The generated block's rows, or why there is none.
bool ParseTable(const std::vector<std::string>& lines, std::vector<Row>& rows, std::string& why) {
  const auto begin = std::find(lines.begin(), lines.end(), kBegin);
  if (begin == lines.end()) {
    why = "no generated port table (the line " + std::string(kBegin) + ")";
    return false;
  }
  const auto end = std::find(begin, lines.end(), kEnd);
  if (end == lines.end()) {
    why = "the port table is not closed by " + std::string(kEnd);
    return false;
  }
  if (end - begin < 3 || *(begin + 1) != kHeader) {
    why = "the port table's header is not \"" + std::string(kHeader) + "\"";
    return false;
  }
  for (auto it = begin + 3; it != end; ++it) {
    const auto c = Cells(*it);
    if (c.size() != 5) {
      why = "a port table row without 5 cells: " + *it;
      return false;
    }
    rows.push_back({Unquote(c[0]), c[1], Unquote(c[2]), c[3], c[4]});
  }
  return true;
}

// Every disagreement between the README's rows and plugin.json's, one line each.
std::vector<std::string> Compare(const std::string& where, const std::vector<Row>& readme,
                                 const std::vector<Row>& declared) {
  std::vector<std::string> out;
  auto find = [](const std::vector<Row>& v, const std::string& port) -> const Row* {
    for (const Row& r : v) {
      if (r.port == port) return &r;
    }
    return nullptr;
  };
  for (const Row& j : declared) {
    const Row* r = find(readme, j.port);
    if (r == nullptr) {
      out.push_back(where + ": port `" + j.port + "` is in plugin.json but not in the README's port table");
      continue;
    }
    const std::pair<const char*, std::pair<std::string, std::string>> fields[] = {
        {"direction", {r->direction, j.direction}},
        {"type", {r->type, j.type}},
        {"units", {r->units, j.units}},
        {"doc", {r->doc, j.doc}}};
    for (const auto& [field, values] : fields) {
      if (values.first != values.second) {
        out.push_back(where + ": port `" + j.port + "`: " + field + ": the README says \"" + values.first +
                      "\", plugin.json says \"" + values.second + "\"");
      }
    }
  }
  for (const Row& r : readme) {
    if (find(declared, r.port) == nullptr) {
      out.push_back(where + ": port `" + r.port + "` is in the README's port table but not in plugin.json");
    }
  }
  return out;
}

// The README with its port table (re)generated.
std::string Rewrite(const std::string& text, const std::string& table) {
  std::vector<std::string> lines = Lines(text);
  std::size_t from = lines.size(), to = lines.size();
  const auto begin = std::find(lines.begin(), lines.end(), kBegin);
  if (begin != lines.end()) {
    from = static_cast<std::size_t>(begin - lines.begin());
    to = static_cast<std::size_t>(std::find(begin, lines.end(), kEnd) - lines.begin()) + 1;
  } else {
    for (std::size_t i = 0; i < lines.size(); ++i) {
      if (lines[i].rfind("| port |", 0) == 0) {
        from = i;
        to = i;
        while (to < lines.size() && lines[to].rfind("|", 0) == 0) ++to;
        break;
      }
    }
  }
  std::string out;
  for (std::size_t i = 0; i < std::min(from, lines.size()); ++i) out += lines[i] + "\n";
  if (from == lines.size()) out += "\n## Ports\n\n";
  out += table + "\n";
  for (std::size_t i = to; i < lines.size(); ++i) out += lines[i] + "\n";
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc == 3 ? argv[1] : "";
  if (mode != "--check" && mode != "--write") {
    std::cerr << "usage: rsoi_port_tables --check|--write PLUGINS_DIR\n";
    return 2;
  }
  fs::path root = fs::absolute(argv[2]).lexically_normal();
  if (!root.has_filename()) root = root.parent_path();  // "plugins/" -> "plugins"
  std::vector<fs::path> manifests;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.path().filename() == "plugin.json" && e.path().parent_path().parent_path().parent_path() == root) {
      manifests.push_back(e.path());  // plugins/<kind>/<name>/plugin.json, not test plugins below test/
    }
  }
  std::sort(manifests.begin(), manifests.end());
  std::vector<std::string> problems;
  for (const fs::path& m : manifests) {
    const fs::path readme = m.parent_path() / "README.md";
    const std::string where = fs::relative(readme, root.parent_path()).string();
    const std::vector<Row> rows = FromPluginJson(json::parse(Read(m)));
    if (!fs::exists(readme)) {
      problems.push_back(where + ": missing");
      continue;
    }
    const std::string text = Read(readme);
    if (mode == "--write") {
      const std::string updated = Rewrite(text, Table(rows));
      if (updated != text) {
        std::ofstream(readme) << updated;
        std::cout << "wrote " << where << "\n";
      }
      continue;
    }
    std::vector<Row> readme_rows;
    std::string why;
    if (!ParseTable(Lines(text), readme_rows, why)) {
      problems.push_back(where + ": " + why);
      continue;
    }
    for (auto& p : Compare(where, readme_rows, rows)) problems.push_back(std::move(p));
  }
  for (const auto& p : problems) std::cerr << p << "\n";
  if (!problems.empty()) {
    std::cerr << problems.size() << " disagreement(s) between plugin READMEs and plugin.json; regenerate the tables "
              << "with rsoi_port_tables --write " << root.string() << "\n";
    return 1;
  }
  if (mode == "--check")
    std::cout << manifests.size() << " plugin READMEs: every port table agrees with its plugin.json\n";
  return 0;
}
