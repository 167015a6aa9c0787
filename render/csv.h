#pragma once
/// A small reader for the run folder's CSV files (docs/run-folder.md): a header row, comma
/// separated,
/// `.` decimal mark, `nan` (or an empty field) for a missing number. Columns are looked up by
/// header name, so a writer may add or reorder columns without breaking a reader.

#include <string>
#include <vector>

namespace render {

class CsvTable {
 public:
  /// Reads the whole file.
  /// @throws std::runtime_error naming the file if it cannot be opened, has no header row, or a row
  /// has a different number of fields than the header (with its line number).
  static CsvTable Read(const std::string& path);

  /// Parses CSV text; `source` names it in error messages.
  static CsvTable Parse(const std::string& text, const std::string& source);

  const std::string& source() const { return source_; }
  const std::vector<std::string>& header() const { return header_; }
  int num_rows() const { return static_cast<int>(rows_.size()); }
  bool Has(const std::string& column) const { return Index(column) >= 0; }

  /// The column as numbers; `nan`, `-nan`, `NaN` and empty fields give NaN.
  /// @throws std::runtime_error naming the file and the column when it is missing, or the file,
  /// line and column when a field is not a number.
  std::vector<double> Numbers(const std::string& column) const;
  /// The column as text. @throws std::runtime_error naming the file and the column when it is
  /// missing.
  std::vector<std::string> Strings(const std::string& column) const;

 private:
  int Index(const std::string& column) const;
  int Require(const std::string& column) const;

  std::string source_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace render
