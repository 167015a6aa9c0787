#pragma once
/// The DQN checkpoint file (docs/design.md §6): what it holds (DqnCheckpoint), its byte layout and
/// its integrity checks. Dqn::Save and Dqn::Load map a learner to and from the record.
///
/// Layout, little-endian:
///   magic "GLDQNCKP" | u32 version | u64 payload_bytes | payload | u32 CRC-32 of all before it
/// payload of version 2: i32 state_dim, i32 num_actions, the DqnConfig in Describe's order
/// (numbers as their C++ type, bools as u8, strings and lists as u64 length + elements), i64
/// env_steps, i64 updates, i64 last_learn_step, the generator's state as text, the online, target
/// and averaged parameters (the last empty when dqn.average_tau is 0), i64 Adam steps, Adam's two
/// moments, the n-step steps held (states, actions, rewards, the last one's next state), u8
/// has_replay [i32 size, i32 head,
/// i64 pushes, states, next states, actions, rewards, dones, discounts of the filled slots], the
/// caller's extra blob.
/// Version 1 (read, no longer written) lacks the config keys added in version 2 (they read as
/// their defaults, which behave as version 1 did), the averaged parameters, the held steps and the
/// replay's discounts (each γ: one-step transitions).

#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "agent/dqn_config.h"

namespace agent {

/// A checkpoint that cannot be written or read: the message names the file and the fault
/// (missing, not a regular file, too large, truncated, corrupted, wrong version, wrong shape).
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The format version this build writes; it reads this one and kOldestCheckpointVersion on.
inline constexpr std::uint32_t kCheckpointVersion = 2;
inline constexpr std::uint32_t kOldestCheckpointVersion = 1;
/// A checkpoint file larger than this is refused unread (a full replay memory of 1e6 transitions
/// of 8-value states is 70 MB).
inline constexpr std::uint64_t kMaxCheckpointBytes = std::uint64_t{4} << 30;

/// The replay memory's filled slots.
struct ReplayRecord {
  int size = 0;
  int head = 0;
  std::int64_t pushes = 0;
  std::vector<float> states;       ///< size × state_dim, slot after slot
  std::vector<float> next_states;  ///< size × state_dim
  std::vector<int> actions;
  std::vector<float> rewards;
  std::vector<std::uint8_t> dones;
  std::vector<float> discounts;
};

/// The steps an n-step learner holds back (agent/n_step.h), oldest first.
struct HeldSteps {
  std::vector<float> states;  ///< held × state_dim, step after step
  std::vector<int> actions;
  std::vector<float> rewards;
  std::vector<float> next;  ///< the state the last held step returned; empty when none is held
};

/// Everything a checkpoint holds.
struct DqnCheckpoint {
  int state_dim = 0;
  int num_actions = 0;
  DqnConfig config;
  std::int64_t env_steps = 0;
  std::int64_t updates = 0;
  std::int64_t last_learn_step = -1;
  std::string rng_state;  ///< std::mt19937_64's text form
  std::vector<float> online;
  std::vector<float> target;
  std::vector<float> averaged;  ///< the greedy weight average; empty when config.average_tau is 0
  std::int64_t adam_steps = 0;
  std::vector<float> adam_first_moment;
  std::vector<float> adam_second_moment;
  HeldSteps held;
  std::optional<ReplayRecord> replay;
  std::string extra;  ///< the caller's opaque blob
};

/// Writes `checkpoint` to `path` atomically (base::WriteFileAtomic).
/// @throws CheckpointError naming the file if it cannot be written.
void WriteCheckpoint(const std::string& path, const DqnCheckpoint& checkpoint);

/// Reads and checks a checkpoint of version kOldestCheckpointVersion to kCheckpointVersion: a
/// regular file of at most kMaxCheckpointBytes, the magic, the version, the length, the CRC, a
/// valid stored config and positive dimensions, every array's size against the stored shape, and
/// nothing after the last field.
/// @throws CheckpointError naming the file and the fault.
DqnCheckpoint ReadCheckpoint(const std::string& path);

/// CRC-32 with the IEEE 802.3 polynomial (reflected 0xEDB88320, initial value and final xor
/// 0xFFFFFFFF), as zlib's crc32: Crc32("123456789") = 0xCBF43926.
std::uint32_t Crc32(std::span<const std::uint8_t> bytes);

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
