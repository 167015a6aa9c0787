#pragma once
/// The frame log (docs/design.md §8): every frame a bus sends and receives, one line each in
/// candump's log format (FormatCandumpLog) with its direction flag (` T` sent, ` R` received), so
/// that canplayer can replay it and python-can (Message.is_rx) or cantools decode it.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "hw/can_frame.h"
#include "hw/emergency_stop.h"

namespace hw {

/// The cap of a run's frame log (`RUN_DIR/real/can.log`), bytes: 64 MiB, about 40 minutes of a
/// 100 Hz loop with three motors (six lines of ~45 bytes a step). Past it the log rotates.
inline constexpr std::uint64_t kCanLogMaxBytes = std::uint64_t{64} << 20;

/// A frame log on a file descriptor. Each Write is one write(2) of whole lines, so a crash loses
/// no line already logged, and the emergency stop can append its own lines to the same descriptor
/// (PrepareLineWrites). Not thread-safe.
class CanLog {
 public:
  /// A log file at `path`, created or truncated. When a write would take the file past
  /// `max_bytes`, it is renamed to `path.1` (replacing an older one) and a new file begins under
  /// the same descriptor number: the newest frames are always kept, at most 2 × max_bytes on disk.
  /// @throws std::runtime_error naming the file when it cannot be created.
  static std::unique_ptr<CanLog> Create(const std::filesystem::path& path, std::uint64_t max_bytes,
                                        std::string interface_name);
  /// A log on `fd` (not owned, never closed, no size bound), e.g. STDOUT_FILENO for a dry run.
  static std::unique_ptr<CanLog> OnDescriptor(int fd, std::string interface_name);
  ~CanLog();
  CanLog(const CanLog&) = delete;
  CanLog& operator=(const CanLog&) = delete;

  /// Logs `frames`, which went `direction` (each line ends in candump's ` R` or ` T`), stamped
  /// with the current wall-clock time. A failed write is remembered (error) and does not stop
  /// later ones.
  void Write(std::span<const CanFrame> frames, FrameDirection direction);
  /// One line per frame sent, time stamped when written (RawWrite::stamp_offset), for the
  /// emergency stop. Classic frames only (asserted: a line must fit RawWrite::kMaxBytes).
  std::vector<RawWrite> PrepareLineWrites(std::span<const CanFrame> frames) const;

  /// The interface column of every line (`can0`).
  const std::string& interface_name() const { return interface_name_; }
  /// Lines written so far, rotations included.
  std::uint64_t lines() const { return lines_; }
  /// The first write or rotation failure in words ("" if none).
  const std::string& error() const { return error_; }

 private:
  CanLog(int fd, bool owned, std::filesystem::path path, std::uint64_t max_bytes,
         std::string interface_name);
  void Rotate();
  void Fail(const std::string& what, int err);

  int fd_;
  bool owned_;
  std::filesystem::path path_;  // empty: not a file of ours, never rotated
  std::uint64_t max_bytes_;
  std::uint64_t bytes_ = 0;
  std::uint64_t lines_ = 0;
  std::string interface_name_;
  std::string error_;
  std::string buffer_;
};

}  // namespace hw
