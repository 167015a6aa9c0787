#pragma once
/// The run folder's CSV files (docs/run-folder.md), written and read: a header row, comma
/// separated, `.` decimal mark, numbers as %.9g, `nan` (or, when reading, an empty field) for a
/// missing number. Columns are looked up by header name, so a writer may add or reorder columns
/// without breaking a reader.

#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

namespace render {

/// A CSV file larger than this is refused unread (a 10,000-cycle eval.csv is about 200 MB).
inline constexpr std::uint64_t kMaxCsvBytes = std::uint64_t{1} << 30;

/// A CSV table built in memory and written atomically (base::WriteFileAtomic).
class CsvWriter {
 public:
  explicit CsvWriter(std::vector<std::string> header);
  /// Starts a new row; then call Add once per column, in header order.
  CsvWriter& Row();
  CsvWriter& Add(double value);
  CsvWriter& Add(long long value);
  CsvWriter& Add(int value) { return Add(static_cast<long long>(value)); }
  CsvWriter& Add(const std::string& value);
  CsvWriter& Add(const char* value) { return Add(std::string(value)); }
  std::size_t rows() const { return rows_; }
  /// Writes the table atomically. A row of the wrong width is a programmer's bug (asserted).
  /// @throws base::FileError naming the path.
  void Write(const std::string& path) const;

 private:
  std::vector<std::string> header_;
  std::string text_;
  std::size_t rows_ = 0;
  std::size_t column_ = 0;
};

/// A CSV file read whole.
class CsvReader {
 public:
  /// Reads the whole file (a regular file of at most kMaxCsvBytes).
  /// @throws std::runtime_error naming the file if it cannot be read, has no header row, or a row
  /// has a different number of fields than the header (with its line number).
  static CsvReader Read(const std::string& path);

  /// Parses CSV text; `source` names it in error messages.
  static CsvReader Parse(const std::string& text, const std::string& source);

  const std::string& source() const { return source_; }
  const std::vector<std::string>& header() const { return header_; }
  int num_rows() const { return static_cast<int>(rows_.size()); }
  bool Has(const std::string& column) const { return Index(column) >= 0; }

  /// One data row, its fields looked up by column name.
  class Row {
   public:
    /// The field as a number; `nan`, `-nan`, `NaN` and an empty field give NaN.
    /// @throws std::runtime_error naming the file and the column when it is missing, or Where()
    /// when the field is not a number.
    double Number(const std::string& column) const;
    /// The field as text. @throws std::runtime_error naming the file and the column when it is
    /// missing.
    const std::string& Text(const std::string& column) const;
    /// "FILE: data row N, column 'COLUMN'", for an error about this field.
    std::string Where(const std::string& column) const;

   private:
    friend class CsvReader;
    Row(const CsvReader& table, int row) : table_(table), row_(row) {}
    const CsvReader& table_;
    int row_;
  };

  /// `read(row)` for every data row, in order. A column is looked for when a row reads it, so a
  /// file without data rows reads as empty whatever its header.
  template <class F>
  auto MapRows(F read) const {
    std::vector<std::invoke_result_t<F&, const Row&>> records;
    records.reserve(rows_.size());
    for (int r = 0; r < num_rows(); ++r) records.push_back(read(Row(*this, r)));
    return records;
  }

 private:
  int Index(const std::string& column) const;
  int Require(const std::string& column) const;

  std::string source_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace render
