#include "agent/checkpoint.h"

#include <algorithm>
#include <array>
#include <bit>
#include <sstream>

#include "agent/mlp.h"
#include "base/files.h"

namespace agent {
namespace {

// The byte layout is the machine's: checkpoints are little-endian files.
static_assert(std::endian::native == std::endian::little, "checkpoints assume little-endian");

constexpr std::array<std::uint8_t, 8> kMagic{'G', 'L', 'D', 'Q', 'N', 'C', 'K', 'P'};
constexpr std::size_t kHeaderBytes = kMagic.size() + sizeof(std::uint32_t) + sizeof(std::uint64_t);
constexpr std::size_t kCrcBytes = sizeof(std::uint32_t);

constexpr std::uint32_t kCrcPolynomial = 0xEDB88320u;  // IEEE 802.3, bit-reflected
constexpr std::uint32_t kCrcInit = 0xFFFFFFFFu;
constexpr int kBitsPerByte = 8;
constexpr int kByteValues = 256;

constexpr std::array<std::uint32_t, kByteValues> MakeCrcTable() {
  std::array<std::uint32_t, kByteValues> table{};
  for (std::uint32_t n = 0; n < kByteValues; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < kBitsPerByte; ++k) c = (c & 1u) ? kCrcPolynomial ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}

constexpr std::array<std::uint32_t, kByteValues> kCrcTable = MakeCrcTable();

std::string What(const std::string& path) {
  return "checkpoint '" + path + "'";
}

// Writes the config's fields in Describe's order, each as its C++ type (bools as u8).
class ConfigWriter : public base::FieldVisitor<ConfigWriter> {
 public:
  explicit ConfigWriter(ByteWriter& w) : w_(w) {}
  template <class T>
  void Visit(std::string_view, const T& field, const base::FieldSpec&) {
    if constexpr (std::is_same_v<T, bool>) {
      w_.Put<std::uint8_t>(field ? 1 : 0);
    } else if constexpr (std::is_arithmetic_v<T>) {
      w_.Put(field);
    } else if constexpr (std::is_same_v<T, std::string>) {
      w_.PutString(field);
    } else {
      w_.PutArray(std::span<const typename T::value_type>(field));
    }
  }

 private:
  ByteWriter& w_;
};

// The config keys a version-1 file does not hold: they keep their defaults, which behave as
// version 1 did (one-step targets, a constant learning rate, the online network acting).
constexpr std::array<std::string_view, 5> kKeysSinceVersion2 = {
    "lr_schedule", "lr_end", "lr_decay_steps", "n_step", "average_tau"};

// Reads what ConfigWriter wrote in file format `version`.
class ConfigReader : public base::FieldVisitor<ConfigReader> {
 public:
  ConfigReader(ByteReader& r, std::uint32_t version) : r_(r), version_(version) {}
  template <class T>
  void Visit(std::string_view key, T& field, const base::FieldSpec&) {
    if (version_ < 2 && std::find(kKeysSinceVersion2.begin(), kKeysSinceVersion2.end(), key) !=
                            kKeysSinceVersion2.end()) {
      return;
    }
    if constexpr (std::is_same_v<T, bool>) {
      field = r_.Get<std::uint8_t>() != 0;
    } else if constexpr (std::is_arithmetic_v<T>) {
      field = r_.Get<T>();
    } else if constexpr (std::is_same_v<T, std::string>) {
      field = r_.GetString();
    } else {
      field = r_.GetArray<typename T::value_type>();
    }
  }

 private:
  ByteReader& r_;
  std::uint32_t version_;
};

// Checks magic, version, length and CRC, and returns the payload and the version. The version is
// checked before
// the CRC so that a file of another version says so, rather than "corrupted"; the declared length
// before the CRC so that a cut file says "truncated".
std::pair<std::span<const std::uint8_t>, std::uint32_t> CheckedPayload(
    std::span<const std::uint8_t> file, const std::string& what) {
  if (file.size() < kMagic.size() || !std::equal(kMagic.begin(), kMagic.end(), file.begin())) {
    throw CheckpointError(what + ": not a gaitlab DQN checkpoint (bad magic number)");
  }
  if (file.size() < kHeaderBytes) {
    throw CheckpointError(what + ": truncated (" + std::to_string(file.size()) +
                          " bytes, shorter than the header)");
  }
  ByteReader header(file.first(kHeaderBytes), what);
  header.Get<std::array<std::uint8_t, kMagic.size()>>();
  const auto version = header.Get<std::uint32_t>();
  if (version < kOldestCheckpointVersion || version > kCheckpointVersion) {
    throw CheckpointError(what + ": wrong format version " + std::to_string(version) +
                          " (this build reads versions " +
                          std::to_string(kOldestCheckpointVersion) + " to " +
                          std::to_string(kCheckpointVersion) + ")");
  }
  const auto payload_bytes = header.Get<std::uint64_t>();
  const std::uint64_t expected = kHeaderBytes + payload_bytes + kCrcBytes;
  if (payload_bytes > file.size() || file.size() < expected) {
    throw CheckpointError(what + ": truncated (" + std::to_string(file.size()) +
                          " bytes, the header says " + std::to_string(expected) + ")");
  }
  if (file.size() > expected) {
    throw CheckpointError(what + ": corrupted (" + std::to_string(file.size() - expected) +
                          " unexpected bytes after the end)");
  }
  const auto body = file.first(kHeaderBytes + payload_bytes);
  std::uint32_t stored_crc;
  std::memcpy(&stored_crc, file.data() + body.size(), kCrcBytes);
  const std::uint32_t crc = Crc32(body);
  if (crc != stored_crc) {
    std::ostringstream msg;
    msg << what << ": corrupted (CRC-32 mismatch: stored 0x" << std::hex << stored_crc
        << ", computed 0x" << crc << ")";
    throw CheckpointError(msg.str());
  }
  return {body.subspan(kHeaderBytes), version};
}

}  // namespace

std::uint32_t Crc32(std::span<const std::uint8_t> bytes) {
  std::uint32_t c = kCrcInit;
  for (std::uint8_t b : bytes) c = kCrcTable[(c ^ b) & 0xFFu] ^ (c >> kBitsPerByte);
  return c ^ kCrcInit;
}

void WriteCheckpoint(const std::string& path, const DqnCheckpoint& c) {
  ByteWriter w;
  w.Put(kMagic);
  w.Put(kCheckpointVersion);
  w.Put<std::uint64_t>(0);  // payload length, patched below
  // Shape and config
  w.Put(c.state_dim);
  w.Put(c.num_actions);
  ConfigWriter config(w);
  base::DescribeConst(c.config, config);
  // Counters and exploration state (ε is a function of env_steps)
  w.Put(c.env_steps);
  w.Put(c.updates);
  w.Put(c.last_learn_step);
  w.PutString(c.rng_state);
  // Networks and optimiser
  w.PutArray(std::span<const float>(c.online));
  w.PutArray(std::span<const float>(c.target));
  w.PutArray(std::span<const float>(c.averaged));
  w.Put(c.adam_steps);
  w.PutArray(std::span<const float>(c.adam_first_moment));
  w.PutArray(std::span<const float>(c.adam_second_moment));
  // The n-step steps held back
  w.PutArray(std::span<const float>(c.held.states));
  w.PutArray(std::span<const int>(c.held.actions));
  w.PutArray(std::span<const float>(c.held.rewards));
  w.PutArray(std::span<const float>(c.held.next));
  // Replay memory (the filled slots only)
  w.Put<std::uint8_t>(c.replay ? 1 : 0);
  if (c.replay) {
    const ReplayRecord& r = *c.replay;
    w.Put(r.size);
    w.Put(r.head);
    w.Put(r.pushes);
    w.PutArray(std::span<const float>(r.states));
    w.PutArray(std::span<const float>(r.next_states));
    w.PutArray(std::span<const int>(r.actions));
    w.PutArray(std::span<const float>(r.rewards));
    w.PutArray(std::span<const std::uint8_t>(r.dones));
    w.PutArray(std::span<const float>(r.discounts));
  }
  w.PutString(c.extra);

  auto& bytes = w.bytes();
  const std::uint64_t payload_bytes = bytes.size() - kHeaderBytes;
  std::memcpy(bytes.data() + kMagic.size() + sizeof(std::uint32_t), &payload_bytes,
              sizeof(payload_bytes));
  w.Put(Crc32(bytes));
  try {
    base::WriteFileAtomic(
        path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  } catch (const base::FileError& e) {
    throw CheckpointError(std::string("checkpoint: ") + e.what());
  }
}

DqnCheckpoint ReadCheckpoint(const std::string& path) {
  const std::string what = What(path);
  std::string file;
  try {
    file = base::ReadFileBounded(path, kMaxCheckpointBytes, "checkpoint");
  } catch (const base::FileError& e) {
    throw CheckpointError(e.what());
  }
  const auto bytes = std::span<const std::uint8_t>(
      reinterpret_cast<const std::uint8_t*>(file.data()), file.size());
  const auto [payload, version] = CheckedPayload(bytes, what);
  ByteReader r(payload, what);
  DqnCheckpoint c;
  c.state_dim = r.Get<int>();
  c.num_actions = r.Get<int>();
  ConfigReader config(r, version);
  c.config.Describe(config);
  if (c.state_dim <= 0 || c.num_actions <= 0) {
    r.Fail("corrupted (stored dimensions " + std::to_string(c.state_dim) + " and " +
           std::to_string(c.num_actions) + " are not positive)");
  }
  try {
    base::Check(c.config, "dqn");
  } catch (const base::InvalidField& e) {
    r.Fail(std::string("corrupted (invalid stored config: ") + e.what() + ")");
  }
  c.env_steps = r.Get<std::int64_t>();
  c.updates = r.Get<std::int64_t>();
  c.last_learn_step = r.Get<std::int64_t>();
  c.rng_state = r.GetString();
  c.online = r.GetArray<float>();
  c.target = r.GetArray<float>();
  if (version >= 2) c.averaged = r.GetArray<float>();
  c.adam_steps = r.Get<std::int64_t>();
  c.adam_first_moment = r.GetArray<float>();
  c.adam_second_moment = r.GetArray<float>();
  if (version >= 2) {
    c.held.states = r.GetArray<float>();
    c.held.actions = r.GetArray<int>();
    c.held.rewards = r.GetArray<float>();
    c.held.next = r.GetArray<float>();
  }
  if (r.Get<std::uint8_t>() != 0) {
    ReplayRecord replay;
    replay.size = r.Get<int>();
    replay.head = r.Get<int>();
    replay.pushes = r.Get<std::int64_t>();
    replay.states = r.GetArray<float>();
    replay.next_states = r.GetArray<float>();
    replay.actions = r.GetArray<int>();
    replay.rewards = r.GetArray<float>();
    replay.dones = r.GetArray<std::uint8_t>();
    if (version >= 2) {
      replay.discounts = r.GetArray<float>();
    } else {
      // Version 1 stored one-step transitions: each bootstraps with γ.
      replay.discounts.assign(replay.dones.size(), static_cast<float>(c.config.gamma));
    }
    c.replay = std::move(replay);
  }
  c.extra = r.GetString();
  if (r.remaining() != 0) r.Fail("corrupted (unexpected bytes after the last field)");
  // The arrays must be those of the stored shape, so that loading allocates no more than the file
  // holds.
  const auto parameters = static_cast<std::size_t>(
      Mlp<float>::ParameterCount(c.state_dim, c.config.hidden, c.num_actions));
  for (const auto& [name, values] :
       {std::pair{"the online network", &c.online}, std::pair{"the target network", &c.target},
        std::pair{"Adam's first moment", &c.adam_first_moment},
        std::pair{"Adam's second moment", &c.adam_second_moment}}) {
    if (values->size() != parameters) {
      r.Fail(std::string("wrong network shape (") + name + " holds " +
             std::to_string(values->size()) + " values, the stored shape needs " +
             std::to_string(parameters) + ")");
    }
  }
  // The average is kept exactly when it acts (version 1 had none, and acted on the online one).
  const std::size_t averaged = c.config.average_tau > 0 ? parameters : 0;
  if (c.averaged.size() != averaged) {
    r.Fail("wrong network shape (the averaged network holds " + std::to_string(c.averaged.size()) +
           " values, dqn.average_tau = " + std::to_string(c.config.average_tau) + " needs " +
           std::to_string(averaged) + ")");
  }
  const std::size_t held = c.held.actions.size();
  const auto state_values = static_cast<std::size_t>(c.state_dim);
  if (held >= static_cast<std::size_t>(c.config.n_step) || c.held.rewards.size() != held ||
      c.held.states.size() != held * state_values ||
      c.held.next.size() != (held > 0 ? state_values : 0)) {
    r.Fail("corrupted (the n-step steps held do not fit dqn.n_step = " +
           std::to_string(c.config.n_step) + " and the state size)");
  }
  if (c.replay) {
    const ReplayRecord& replay = *c.replay;
    const auto n = static_cast<std::size_t>(std::max(replay.size, 0));
    const auto values = n * static_cast<std::size_t>(c.state_dim);
    if (replay.size < 0 || replay.size > c.config.replay_capacity || replay.head < 0 ||
        replay.head >= c.config.replay_capacity || replay.pushes < replay.size ||
        replay.states.size() != values || replay.next_states.size() != values ||
        replay.actions.size() != n || replay.rewards.size() != n || replay.dones.size() != n ||
        replay.discounts.size() != n) {
      r.Fail("corrupted (the replay memory's cursor or arrays do not match its size)");
    }
  }
  return c;
}

}  // namespace agent
