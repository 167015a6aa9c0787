#include "render/csv.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace render {
namespace {

std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  // getline drops a trailing empty field ("a,b," has three fields).
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

std::string Trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r\"");
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(" \t\r\"");
  return s.substr(first, last - first + 1);
}

}  // namespace

CsvTable CsvTable::Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return Parse(text.str(), path);
}

CsvTable CsvTable::Parse(const std::string& text, const std::string& source) {
  CsvTable table;
  table.source_ = source;
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_number;
    if (Trim(line).empty()) continue;
    std::vector<std::string> fields = SplitFields(line);
    for (auto& f : fields) f = Trim(f);
    if (!have_header) {
      table.header_ = std::move(fields);
      have_header = true;
      continue;
    }
    if (fields.size() != table.header_.size()) {
      throw std::runtime_error(source + ":" + std::to_string(line_number) + ": " +
                               std::to_string(fields.size()) + " fields, the header has " +
                               std::to_string(table.header_.size()));
    }
    table.rows_.push_back(std::move(fields));
  }
  if (!have_header) throw std::runtime_error(source + ": empty file, expected a header row");
  return table;
}

int CsvTable::Index(const std::string& column) const {
  for (size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == column) return static_cast<int>(i);
  }
  return -1;
}

int CsvTable::Require(const std::string& column) const {
  const int i = Index(column);
  if (i < 0) throw std::runtime_error(source_ + ": missing column '" + column + "'");
  return i;
}

std::vector<double> CsvTable::Numbers(const std::string& column) const {
  const int c = Require(column);
  std::vector<double> values;
  values.reserve(rows_.size());
  for (size_t r = 0; r < rows_.size(); ++r) {
    const std::string& s = rows_[r][c];
    if (s.empty() || s == "nan" || s == "-nan" || s == "NaN" || s == "NAN") {
      values.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0') {
      // Row r is data row r, the header is one line above; blank lines are rare enough that the
      // row number ("data row") is given rather than guessing the physical line.
      throw std::runtime_error(source_ + ": data row " + std::to_string(r + 1) + ", column '" +
                               column + "': '" + s + "' is not a number");
    }
    values.push_back(v);
  }
  return values;
}

std::vector<std::string> CsvTable::Strings(const std::string& column) const {
  const int c = Require(column);
  std::vector<std::string> values;
  values.reserve(rows_.size());
  for (const auto& row : rows_) values.push_back(row[c]);
  return values;
}

}  // namespace render
