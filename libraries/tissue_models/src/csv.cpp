#include "csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>

#include "rsoi/tissue/trial.hpp"

namespace rsoi::tissue::detail {
namespace {

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    std::string cell = line.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    const auto first = cell.find_first_not_of(" \t");
    const auto last = cell.find_last_not_of(" \t");
    out.push_back(first == std::string::npos ? std::string() : cell.substr(first, last - first + 1));
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  return out;
}

}  // namespace

CsvFile::CsvFile(const std::filesystem::path& file) : file_(file.string()) {
  std::ifstream in(file);
  if (!in) throw TrialFormatError(file_ + ": cannot open the file for reading");
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (header_.empty()) {
      if (line.empty() || line.front() == '#') continue;
      header_ = Split(line);
      header_line_ = number;
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> cells = Split(line);
    if (cells.size() != header_.size()) {
      throw TrialFormatError(file_ + ":" + std::to_string(number) + ": expected " + std::to_string(header_.size()) +
                             " comma-separated fields (as in the header on line " + std::to_string(header_line_) +
                             "), got " + std::to_string(cells.size()));
    }
    cells_.push_back(std::move(cells));
    lines_.push_back(number);
  }
  if (header_.empty()) throw TrialFormatError(file_ + ": empty file; expected a header line naming the columns");
}

std::optional<std::size_t> CsvFile::Column(const std::string& name) const {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name) return i;
  }
  return std::nullopt;
}

std::size_t CsvFile::Require(const std::string& name, const std::string& expected_columns) const {
  if (auto c = Column(name)) return *c;
  std::string got;
  for (const std::string& h : header_) got += (got.empty() ? "" : ",") + h;
  throw TrialFormatError(file_ + ":" + std::to_string(header_line_) + ": missing column \"" + name +
                         "\"; expected the columns " + expected_columns + ", got " + got);
}

double CsvFile::Number(std::size_t row, std::size_t column) const {
  const std::string& cell = cells_[row][column];
  double value = 0.0;
  const char* end = cell.data() + cell.size();
  const auto [ptr, ec] = std::from_chars(cell.data(), end, value);
  if (cell.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) {
    Fail(row, column, "expected a finite number, got \"" + cell + "\"");
  }
  return value;
}

void CsvFile::Fail(std::size_t row, std::size_t column, const std::string& what) const {
  throw TrialFormatError(file_ + ":" + std::to_string(lines_[row]) + ": column " + std::to_string(column + 1) + " (" +
                         header_[column] + "): " + what);
}

}  // namespace rsoi::tissue::detail
