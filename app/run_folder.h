#pragma once
/// The run folder of DESIGN §6 and docs/run-folder.md: atomic file writes and CSV tables.

#include <filesystem>
#include <string>
#include <vector>

namespace app {

/// Writes `text` to `path` atomically: a temporary file in the same folder, then rename, so a run
/// killed at any moment leaves only whole files. @throws std::runtime_error naming the path.
void WriteFileAtomic(const std::filesystem::path& path, const std::string& text);

/// Reads a whole file. @throws std::runtime_error naming the path.
std::string ReadFile(const std::filesystem::path& path);

/// A CSV table built in memory and written atomically (numbers as %.9g, NaN as `nan`).
class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> header);
  /// Starts a new row; then call Add once per column, in header order.
  CsvTable& Row();
  CsvTable& Add(double value);
  CsvTable& Add(long long value);
  CsvTable& Add(int value) { return Add(static_cast<long long>(value)); }
  CsvTable& Add(const std::string& value);
  CsvTable& Add(const char* value) { return Add(std::string(value)); }
  std::size_t rows() const { return rows_; }
  /// Writes the table atomically. A row of the wrong width is a programmer's bug (asserted).
  void Write(const std::filesystem::path& path) const;

 private:
  std::vector<std::string> header_;
  std::string text_;
  std::size_t rows_ = 0;
  std::size_t column_ = 0;
};

}  // namespace app
