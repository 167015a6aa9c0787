#include "app/run_folder.h"

#include <cassert>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <unistd.h>

namespace app {

void WriteFileAtomic(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp =
      path.parent_path() / ("." + path.filename().string() + ".tmp" + std::to_string(getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("failed writing " + tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + path.string() + ": " +
                             ec.message());
  }
}

std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

CsvTable::CsvTable(std::vector<std::string> header) : header_(std::move(header)) {
  for (std::size_t i = 0; i < header_.size(); ++i) text_ += (i ? "," : "") + header_[i];
  text_ += "\n";
  column_ = header_.size();
}

CsvTable& CsvTable::Row() {
  assert(column_ == header_.size() && "previous CSV row incomplete");
  if (rows_ > 0) text_ += "\n";
  ++rows_;
  column_ = 0;
  return *this;
}

CsvTable& CsvTable::Add(double value) {
  if (std::isnan(value)) return Add(std::string("nan"));
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.9g", value);
  return Add(std::string(buf));
}

CsvTable& CsvTable::Add(long long value) {
  return Add(std::to_string(value));
}

CsvTable& CsvTable::Add(const std::string& value) {
  assert(column_ < header_.size() && "too many CSV columns");
  if (column_ > 0) text_ += ",";
  text_ += value;
  ++column_;
  return *this;
}

void CsvTable::Write(const std::filesystem::path& path) const {
  assert(column_ == header_.size() && "last CSV row incomplete");
  WriteFileAtomic(path, rows_ > 0 ? text_ + "\n" : text_);
}

}  // namespace app
