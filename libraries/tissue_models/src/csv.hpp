#pragma once
/// @file A small strict CSV reader for trial and recording files: comma-separated, a header
/// line, no quoting; every error names file, line and column.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace rsoi::tissue::detail {

class CsvFile {
 public:
  /// Reads the whole file. Leading lines starting with '#' and blank lines are skipped; the first
  /// other line is the header. Throws TrialFormatError.
  explicit CsvFile(const std::filesystem::path& file);

  const std::vector<std::string>& header() const { return header_; }
  std::size_t rows() const { return cells_.size(); }
  std::optional<std::size_t> Column(const std::string& name) const;
  /// The column's index; throws naming the expected and the present columns.
  std::size_t Require(const std::string& name, const std::string& expected_columns) const;
  const std::string& Cell(std::size_t row, std::size_t column) const { return cells_[row][column]; }
  /// The cell as a finite number; throws "file:line: column N (name): expected a finite number, got ...".
  double Number(std::size_t row, std::size_t column) const;
  /// Throws TrialFormatError with "file:line: column N (name): <what>".
  [[noreturn]] void Fail(std::size_t row, std::size_t column, const std::string& what) const;
  std::size_t Line(std::size_t row) const { return lines_[row]; }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::size_t header_line_ = 0;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> cells_;
  std::vector<std::size_t> lines_;
};

}  // namespace rsoi::tissue::detail
