#pragma once
/// Checkpoint file plumbing: the error type, CRC-32, byte (de)serialisation and atomic writes.
/// The file layout itself is Dqn's (dqn.cpp); see Dqn::Save.

#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace agent {

/// A checkpoint that cannot be written or read: the message names the file and the fault
/// (missing, truncated, corrupted, wrong version, wrong shape).
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// CRC-32 with the IEEE 802.3 polynomial (reflected 0xEDB88320, initial value and final xor
/// 0xFFFFFFFF), as zlib's crc32: Crc32("123456789") = 0xCBF43926.
std::uint32_t Crc32(std::span<const std::uint8_t> bytes);

/// Writes `bytes` to `path` atomically: to `path + ".tmp"` in the same folder, flushed to disk,
/// then renamed over `path`, so a reader sees the old file or the new one, never a part.
/// @throws CheckpointError naming the file if any step fails.
void WriteFileAtomically(const std::string& path, std::span<const std::uint8_t> bytes);

/// Reads a whole file. @throws CheckpointError naming the file if it cannot be read.
std::vector<std::uint8_t> ReadFile(const std::string& path);

/// Appends little-endian plain values to a byte buffer.
class ByteWriter {
 public:
  template <typename T>
  void Put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  template <typename T>
  void PutArray(std::span<const T> values) {
    static_assert(std::is_trivially_copyable_v<T>);
    Put<std::uint64_t>(values.size());
    const auto* p = reinterpret_cast<const std::uint8_t*>(values.data());
    bytes_.insert(bytes_.end(), p, p + values.size_bytes());
  }
  void PutString(const std::string& s) { PutArray(std::span<const char>(s.data(), s.size())); }
  std::vector<std::uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

/// Reads what ByteWriter wrote; running past the end throws CheckpointError("<what>: corrupted").
class ByteReader {
 public:
  /// `what` prefixes error messages (e.g. "checkpoint 'runs/x/last.ckpt'").
  ByteReader(std::span<const std::uint8_t> bytes, std::string what)
      : bytes_(bytes), what_(std::move(what)) {}

  template <typename T>
  T Get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    std::memcpy(&value, Take(sizeof(T)), sizeof(T));
    return value;
  }
  /// Reads an array written by PutArray into `out`, which must already have the stored length.
  template <typename T>
  void GetArrayInto(std::span<T> out, const char* field) {
    const auto n = Get<std::uint64_t>();
    if (n != out.size()) {
      Fail(std::string("wrong network shape (") + field + " holds " + std::to_string(n) +
           " values, the stored shape needs " + std::to_string(out.size()) + ")");
    }
    const std::uint8_t* from = Take(out.size_bytes());
    // memcpy's pointers must be valid even for zero bytes, and an empty span's may be null.
    if (!out.empty()) std::memcpy(out.data(), from, out.size_bytes());
  }
  template <typename T>
  std::vector<T> GetArray() {
    const auto n = Get<std::uint64_t>();
    if (n > remaining() / sizeof(T)) Fail("corrupted (an array runs past the end of the data)");
    std::vector<T> out(n);
    const std::uint8_t* from = Take(n * sizeof(T));
    if (n > 0) std::memcpy(out.data(), from, n * sizeof(T));
    return out;
  }
  std::string GetString() {
    const auto chars = GetArray<char>();
    return {chars.begin(), chars.end()};
  }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  [[noreturn]] void Fail(const std::string& fault) const {
    throw CheckpointError(what_ + ": " + fault);
  }

 private:
  const std::uint8_t* Take(std::size_t n) {
    if (n > remaining()) Fail("corrupted (a field runs past the end of the data)");
    const std::uint8_t* p = bytes_.data() + pos_;
    pos_ += n;
    return p;
  }

  std::span<const std::uint8_t> bytes_;
  std::string what_;
  std::size_t pos_ = 0;
};

}  // namespace agent
