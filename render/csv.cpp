#include "render/csv.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "base/demand.h"
#include "base/files.h"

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

CsvWriter::CsvWriter(std::vector<std::string> header) : header_(std::move(header)) {
  for (std::size_t i = 0; i < header_.size(); ++i) text_ += (i ? "," : "") + header_[i];
  text_ += "\n";
  column_ = header_.size();
}

CsvWriter& CsvWriter::Row() {
  GAITLAB_DEMAND(column_ == header_.size() && "previous CSV row incomplete");
  if (rows_ > 0) text_ += "\n";
  ++rows_;
  column_ = 0;
  return *this;
}

CsvWriter& CsvWriter::Add(double value) {
  if (std::isnan(value)) return Add(std::string("nan"));
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.9g", value);
  return Add(std::string(buf));
}

CsvWriter& CsvWriter::Add(long long value) {
  return Add(std::to_string(value));
}

CsvWriter& CsvWriter::Add(const std::string& value) {
  GAITLAB_DEMAND(column_ < header_.size() && "too many CSV columns");
  if (column_ > 0) text_ += ",";
  text_ += value;
  ++column_;
  return *this;
}

void CsvWriter::Write(const std::string& path) const {
  GAITLAB_DEMAND(column_ == header_.size() && "last CSV row incomplete");
  base::WriteFileAtomic(path, rows_ > 0 ? text_ + "\n" : text_);
}

CsvReader CsvReader::Read(const std::string& path) {
  return Parse(base::ReadFileBounded(path, kMaxCsvBytes, "CSV file"), path);
}

CsvReader CsvReader::Parse(const std::string& text, const std::string& source) {
  CsvReader table;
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

int CsvReader::Index(const std::string& column) const {
  for (size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == column) return static_cast<int>(i);
  }
  return -1;
}

int CsvReader::Require(const std::string& column) const {
  const int i = Index(column);
  if (i < 0) throw std::runtime_error(source_ + ": missing column '" + column + "'");
  return i;
}

double CsvReader::Row::Number(const std::string& column) const {
  const std::string& s = Text(column);
  if (s.empty() || s == "nan" || s == "-nan" || s == "NaN" || s == "NAN") {
    return std::numeric_limits<double>::quiet_NaN();
  }
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0') {
    throw std::runtime_error(Where(column) + ": '" + s + "' is not a number");
  }
  return v;
}

const std::string& CsvReader::Row::Text(const std::string& column) const {
  return table_.rows_[row_][table_.Require(column)];
}

std::string CsvReader::Row::Where(const std::string& column) const {
  // Row r is data row r + 1, the header one line above; blank lines are rare enough that the
  // data row is given rather than a guess at the physical line.
  return table_.source_ + ": data row " + std::to_string(row_ + 1) + ", column '" + column + "'";
}

}  // namespace render
