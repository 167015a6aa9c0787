#include "hw/can_log.h"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

#include <fcntl.h>
#include <unistd.h>

#include "base/demand.h"

namespace hw {
namespace {

std::int64_t NowUnixUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

int OpenLogFile(const std::filesystem::path& path) {
  return ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
}

}  // namespace

std::unique_ptr<CanLog> CanLog::Create(const std::filesystem::path& path, std::uint64_t max_bytes,
                                       std::string interface_name) {
  const int fd = OpenLogFile(path);
  if (fd < 0) {
    throw std::runtime_error("frame log " + path.string() + ": " + std::strerror(errno));
  }
  return std::unique_ptr<CanLog>(
      new CanLog(fd, /*owned=*/true, path, max_bytes, std::move(interface_name)));
}

std::unique_ptr<CanLog> CanLog::OnDescriptor(int fd, std::string interface_name) {
  return std::unique_ptr<CanLog>(new CanLog(fd, /*owned=*/false, {}, 0, std::move(interface_name)));
}

CanLog::CanLog(int fd, bool owned, std::filesystem::path path, std::uint64_t max_bytes,
               std::string interface_name)
    : fd_(fd),
      owned_(owned),
      path_(std::move(path)),
      max_bytes_(max_bytes),
      interface_name_(std::move(interface_name)) {}

CanLog::~CanLog() {
  if (owned_) ::close(fd_);
}

void CanLog::Fail(const std::string& what, int err) {
  if (error_.empty()) error_ = what + ": " + std::strerror(err);
}

void CanLog::Rotate() {
  // The old file keeps its name as path.1; a new file takes over the same descriptor number, so
  // that the emergency stop's prepared writes (which hold the number) land in the new file.
  const std::filesystem::path old = path_.string() + ".1";
  if (::rename(path_.c_str(), old.c_str()) != 0)
    return Fail("frame log: rename to " + old.string(), errno);
  const int fresh = OpenLogFile(path_);
  if (fresh < 0) return Fail("frame log: " + path_.string(), errno);
  if (::dup2(fresh, fd_) < 0) Fail("frame log: dup2", errno);
  ::close(fresh);
  bytes_ = 0;
}

void CanLog::Write(std::span<const CanFrame> frames) {
  if (frames.empty()) return;
  const std::int64_t now_us = NowUnixUs();
  buffer_.clear();
  for (const CanFrame& frame : frames) {
    buffer_ += FormatCandumpLog(now_us, interface_name_, frame);
    buffer_ += '\n';
  }
  if (!path_.empty() && bytes_ > 0 && bytes_ + buffer_.size() > max_bytes_) Rotate();
  const ssize_t n = ::write(fd_, buffer_.data(), buffer_.size());
  if (n != static_cast<ssize_t>(buffer_.size())) {
    Fail("frame log: write", n < 0 ? errno : EIO);
    return;
  }
  bytes_ += buffer_.size();
  lines_ += frames.size();
}

std::vector<RawWrite> CanLog::PrepareLineWrites(std::span<const CanFrame> frames) const {
  std::vector<RawWrite> writes;
  for (const CanFrame& frame : frames) {
    const std::string line = FormatCandumpLog(0, interface_name_, frame) + "\n";
    GAITLAB_DEMAND(line.size() <= RawWrite::kMaxBytes);
    RawWrite w;
    w.fd = fd_;
    w.len = std::min(line.size(), RawWrite::kMaxBytes);
    std::memcpy(w.bytes.data(), line.data(), w.len);
    w.stamp_offset = kCandumpStampOffset;
    writes.push_back(w);
  }
  return writes;
}

}  // namespace hw
