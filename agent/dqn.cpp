#include "agent/dqn.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "agent/td_loss.h"

namespace agent {
namespace {

// Checkpoint layout (little-endian):
//   magic[8] | u32 version | u64 payload_bytes | payload | u32 CRC-32 of everything before it
// The version is checked before the CRC so that a file of another version says so, rather than
// "corrupted"; the declared length before the CRC so that a cut file says "truncated".
constexpr std::array<std::uint8_t, 8> kMagic{'G', 'L', 'D', 'Q', 'N', 'C', 'K', 'P'};
constexpr std::size_t kHeaderBytes = kMagic.size() + sizeof(std::uint32_t) + sizeof(std::uint64_t);
constexpr std::size_t kCrcBytes = sizeof(std::uint32_t);

const DqnConfig& Validated(const DqnConfig& config, int state_dim, int num_actions) {
  config.Validate();
  if (state_dim <= 0) {
    throw std::invalid_argument("agent::Dqn: state_dim = " + std::to_string(state_dim) +
                                " must be positive");
  }
  if (num_actions <= 0) {
    throw std::invalid_argument("agent::Dqn: num_actions = " + std::to_string(num_actions) +
                                " must be positive");
  }
  return config;
}

EpsilonSchedule MakeSchedule(const DqnConfig& c) {
  const EpsilonDecay decay =
      c.epsilon_decay == "exponential" ? EpsilonDecay::kExponential : EpsilonDecay::kLinear;
  return {decay, c.epsilon_start, c.epsilon_end, c.epsilon_decay_steps};
}

AdamOptions MakeAdamOptions(const DqnConfig& c) {
  return {.lr = c.lr,
          .beta1 = c.adam_beta1,
          .beta2 = c.adam_beta2,
          .epsilon = c.adam_epsilon,
          .max_grad_norm = c.max_grad_norm};
}

std::string ShapeString(int state_dim, const std::vector<int>& hidden, int num_actions) {
  std::string s = std::to_string(state_dim);
  for (int h : hidden) s += "-" + std::to_string(h);
  return s + "-" + std::to_string(num_actions);
}

void PutConfig(ByteWriter& w, const DqnConfig& c) {
  w.PutArray(std::span<const int>(c.hidden));
  w.Put(c.lr);
  w.Put(c.adam_beta1);
  w.Put(c.adam_beta2);
  w.Put(c.adam_epsilon);
  w.Put(c.max_grad_norm);
  w.Put(c.gamma);
  w.Put(c.huber_delta);
  w.Put<std::uint8_t>(c.double_dqn ? 1 : 0);
  w.Put(c.replay_capacity);
  w.Put(c.batch_size);
  w.Put(c.learning_starts);
  w.Put(c.train_every);
  w.Put(c.gradient_steps);
  w.PutString(c.target_update);
  w.Put(c.tau);
  w.Put(c.target_sync_every);
  w.Put(c.epsilon_start);
  w.Put(c.epsilon_end);
  w.Put(c.epsilon_decay_steps);
  w.PutString(c.epsilon_decay);
}

DqnConfig GetConfig(ByteReader& r) {
  DqnConfig c;
  c.hidden = r.GetArray<int>();
  c.lr = r.Get<double>();
  c.adam_beta1 = r.Get<double>();
  c.adam_beta2 = r.Get<double>();
  c.adam_epsilon = r.Get<double>();
  c.max_grad_norm = r.Get<double>();
  c.gamma = r.Get<double>();
  c.huber_delta = r.Get<double>();
  c.double_dqn = r.Get<std::uint8_t>() != 0;
  c.replay_capacity = r.Get<int>();
  c.batch_size = r.Get<int>();
  c.learning_starts = r.Get<std::int64_t>();
  c.train_every = r.Get<int>();
  c.gradient_steps = r.Get<int>();
  c.target_update = r.GetString();
  c.tau = r.Get<double>();
  c.target_sync_every = r.Get<std::int64_t>();
  c.epsilon_start = r.Get<double>();
  c.epsilon_end = r.Get<double>();
  c.epsilon_decay_steps = r.Get<std::int64_t>();
  c.epsilon_decay = r.GetString();
  return c;
}

// Reads the header, checks magic, version, length and CRC, and returns the payload.
std::span<const std::uint8_t> CheckedPayload(const std::vector<std::uint8_t>& file,
                                             const std::string& what) {
  if (file.size() < kMagic.size() || !std::equal(kMagic.begin(), kMagic.end(), file.begin())) {
    throw CheckpointError(what + ": not a gaitlab DQN checkpoint (bad magic number)");
  }
  if (file.size() < kHeaderBytes) {
    throw CheckpointError(what + ": truncated (" + std::to_string(file.size()) +
                          " bytes, shorter than the header)");
  }
  ByteReader header(std::span<const std::uint8_t>(file).first(kHeaderBytes), what);
  header.Get<std::array<std::uint8_t, kMagic.size()>>();
  const auto version = header.Get<std::uint32_t>();
  if (version != Dqn::kCheckpointVersion) {
    throw CheckpointError(what + ": wrong format version " + std::to_string(version) +
                          " (this build reads version " + std::to_string(Dqn::kCheckpointVersion) +
                          ")");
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
  const auto body = std::span<const std::uint8_t>(file).first(kHeaderBytes + payload_bytes);
  std::uint32_t stored_crc;
  std::memcpy(&stored_crc, file.data() + body.size(), kCrcBytes);
  const std::uint32_t crc = Crc32(body);
  if (crc != stored_crc) {
    std::ostringstream msg;
    msg << what << ": corrupted (CRC-32 mismatch: stored 0x" << std::hex << stored_crc
        << ", computed 0x" << crc << ")";
    throw CheckpointError(msg.str());
  }
  return body.subspan(kHeaderBytes);
}

}  // namespace

Dqn::Dqn(int state_dim, int num_actions, const DqnConfig& config, std::uint64_t seed)
    : state_dim_(state_dim),
      num_actions_(num_actions),
      config_(Validated(config, state_dim, num_actions)),
      schedule_(MakeSchedule(config_)),
      rng_(seed),
      online_(state_dim, config_.hidden, num_actions),
      target_(state_dim, config_.hidden, num_actions),
      adam_(online_.num_parameters(), MakeAdamOptions(config_)),
      replay_(config_.replay_capacity, state_dim) {
  online_.InitializeHe(rng_);
  std::copy(online_.parameters().begin(), online_.parameters().end(), target_.parameters().begin());
  const int batch = config_.batch_size;
  s_.resize(state_dim, batch);
  s_next_.resize(state_dim, batch);
  indices_.resize(batch);
  actions_.resize(batch);
  next_actions_.resize(batch);
  rewards_.resize(batch);
  dones_.resize(batch);
  next_values_.resize(batch);
  targets_.resize(batch);
  grad_q_.resize(batch);
  gradient_.resize(online_.num_parameters());
  ws_online_ = online_.MakeWorkspace(batch);
  ws_next_ = online_.MakeWorkspace(batch);
  ws_target_next_ = target_.MakeWorkspace(batch);
  ws_act_ = online_.MakeWorkspace(1);
}

int Dqn::Act(std::span<const float> state) {
  // Both draws happen on every call, so the generator's sequence does not depend on ε's value.
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  std::uniform_int_distribution<int> any_action(0, num_actions_ - 1);
  const bool explore = coin(rng_) < epsilon();
  const int random_action = any_action(rng_);
  return explore ? random_action : ActGreedy(state);
}

int Dqn::ActGreedy(std::span<const float> state) const {
  assert(static_cast<int>(state.size()) == state_dim_);
  const auto& q =
      online_.Forward(Eigen::Map<const Network::Matrix>(state.data(), state_dim_, 1), ws_act_);
  Eigen::Index best = 0;
  q.col(0).maxCoeff(&best);
  return static_cast<int>(best);
}

std::vector<float> Dqn::QValues(std::span<const float> state) const {
  assert(static_cast<int>(state.size()) == state_dim_);
  const auto& q =
      online_.Forward(Eigen::Map<const Network::Matrix>(state.data(), state_dim_, 1), ws_act_);
  return {q.data(), q.data() + num_actions_};
}

void Dqn::Remember(std::span<const float> s, int action, float reward,
                   std::span<const float> s_next, bool terminal) {
  assert(action >= 0 && action < num_actions_);
  replay_.Push(s, action, reward, s_next, terminal);
  ++env_steps_;
}

float Dqn::Learn() {
  if (env_steps_ == last_learn_step_) return std::numeric_limits<float>::quiet_NaN();
  last_learn_step_ = env_steps_;
  const bool due = env_steps_ >= config_.learning_starts && replay_.size() >= config_.batch_size &&
                   env_steps_ % config_.train_every == 0;
  if (!due) return std::numeric_limits<float>::quiet_NaN();
  double loss_sum = 0;
  for (int k = 0; k < config_.gradient_steps; ++k) {
    loss_sum += Update();
    ++updates_;
    SyncTarget();
  }
  return static_cast<float>(loss_sum / config_.gradient_steps);
}

float Dqn::Update() {
  const auto batch = static_cast<Eigen::Index>(config_.batch_size);
  // Sample
  replay_.SampleIndices(rng_, indices_);
  replay_.Gather(indices_, s_, actions_, rewards_, s_next_, dones_);

  // TD target: r + γ(1 − done) · Q_target(s', a*), a* = argmax Q_online(s', ·) for Double DQN,
  // argmax Q_target(s', ·) otherwise. Double DQN needs only a*'s value of the target network.
  const auto gamma = static_cast<float>(config_.gamma);
  const Network& chooser = config_.double_dqn ? online_ : target_;
  chooser.ForwardMax(s_next_, ws_next_, next_actions_, next_values_);
  if (config_.double_dqn) {
    const Network::Vector& q_target = target_.ForwardRows(s_next_, next_actions_, ws_target_next_);
    std::copy(q_target.begin(), q_target.end(), next_values_.begin());
  }
  for (Eigen::Index b = 0; b < batch; ++b) {
    targets_[b] = rewards_[b] + gamma * (1.0f - dones_[b]) * next_values_[b];
  }

  // Loss and gradient step
  const Network::Vector& q = online_.ForwardRows(s_, actions_, ws_online_);
  const float loss = HuberTdLoss<float>({q.data(), targets_.size()}, targets_,
                                        static_cast<float>(config_.huber_delta), grad_q_);
  online_.BackwardRows(grad_q_, ws_online_, gradient_);
  adam_.Step(online_.parameters(), gradient_);
  return loss;
}

void Dqn::SyncTarget() {
  const auto n = static_cast<Eigen::Index>(online_.num_parameters());
  Eigen::Map<const Eigen::VectorXf> theta(online_.parameters().data(), n);
  Eigen::Map<Eigen::VectorXf> theta_target(target_.parameters().data(), n);
  if (config_.target_update == "polyak") {
    const auto tau = static_cast<float>(config_.tau);
    theta_target = (1.0f - tau) * theta_target + tau * theta;
  } else if (updates_ % config_.target_sync_every == 0) {
    theta_target = theta;
  }
}

void Dqn::Save(const std::string& path, bool include_replay, const std::string& extra) const {
  ByteWriter w;
  w.Put(kMagic);
  w.Put(kCheckpointVersion);
  w.Put<std::uint64_t>(0);  // payload length, patched below
  // Shape
  w.Put(state_dim_);
  w.Put(num_actions_);
  PutConfig(w, config_);
  // Counters and exploration state (ε is a function of env_steps_)
  w.Put(env_steps_);
  w.Put(updates_);
  w.Put(last_learn_step_);
  std::ostringstream rng_text;
  rng_text << rng_;
  w.PutString(rng_text.str());
  // Networks and optimiser
  w.PutArray(online_.parameters());
  w.PutArray(target_.parameters());
  w.Put(adam_.steps());
  w.PutArray(adam_.first_moment());
  w.PutArray(adam_.second_moment());
  // Replay memory (the filled slots only)
  w.Put<std::uint8_t>(include_replay ? 1 : 0);
  if (include_replay) {
    const auto n = static_cast<std::size_t>(replay_.size());
    const auto dim = static_cast<std::size_t>(state_dim_);
    w.Put(replay_.size());
    w.Put(replay_.head());
    w.Put(replay_.pushes());
    w.PutArray(std::span<const float>(replay_.states().data(), n * dim));
    w.PutArray(std::span<const float>(replay_.next_states().data(), n * dim));
    w.PutArray(std::span<const int>(replay_.actions()).first(n));
    w.PutArray(std::span<const float>(replay_.rewards()).first(n));
    w.PutArray(std::span<const std::uint8_t>(replay_.dones()).first(n));
  }
  w.PutString(extra);

  auto& bytes = w.bytes();
  const std::uint64_t payload_bytes = bytes.size() - kHeaderBytes;
  std::memcpy(bytes.data() + kMagic.size() + sizeof(std::uint32_t), &payload_bytes,
              sizeof(payload_bytes));
  const std::uint32_t crc = Crc32(bytes);
  w.Put(crc);
  WriteFileAtomically(path, bytes);
}

Dqn Dqn::Load(const std::string& path) {
  const std::string what = "checkpoint '" + path + "'";
  const std::vector<std::uint8_t> file = ReadFile(path);
  ByteReader r(CheckedPayload(file, what), what);
  const int state_dim = r.Get<int>();
  const int num_actions = r.Get<int>();
  DqnConfig config = GetConfig(r);
  try {
    if (state_dim <= 0 || num_actions <= 0) throw std::invalid_argument("bad dimensions");
    config.Validate();
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(what + ": corrupted (invalid stored config: " + e.what() + ")");
  }
  Dqn dqn(state_dim, num_actions, config, 0);
  dqn.ReadCheckpoint(path, /*check_shape=*/false);
  return dqn;
}

void Dqn::Restore(const std::string& path) {
  ReadCheckpoint(path, /*check_shape=*/true);
}

void Dqn::ReadCheckpoint(const std::string& path, bool check_shape) {
  const std::string what = "checkpoint '" + path + "'";
  const std::vector<std::uint8_t> file = ReadFile(path);
  ByteReader r(CheckedPayload(file, what), what);
  // Shape
  const int state_dim = r.Get<int>();
  const int num_actions = r.Get<int>();
  DqnConfig config = GetConfig(r);
  if (check_shape &&
      (state_dim != state_dim_ || num_actions != num_actions_ || config.hidden != config_.hidden)) {
    throw CheckpointError(what + ": wrong network shape (the file holds " +
                          ShapeString(state_dim, config.hidden, num_actions) + ", this agent is " +
                          ShapeString(state_dim_, config_.hidden, num_actions_) + ")");
  }
  try {
    config.Validate();
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(what + ": corrupted (invalid stored config: " + e.what() + ")");
  }
  // Read into a fresh learner of the file's config so a failure half-way leaves *this untouched.
  Dqn loaded(state_dim_, num_actions_, config, 0);
  loaded.env_steps_ = r.Get<std::int64_t>();
  loaded.updates_ = r.Get<std::int64_t>();
  loaded.last_learn_step_ = r.Get<std::int64_t>();
  std::istringstream rng_text(r.GetString());
  rng_text >> loaded.rng_;
  if (!rng_text) r.Fail("corrupted (unreadable generator state)");
  r.GetArrayInto(loaded.online_.parameters(), "the online network");
  r.GetArrayInto(loaded.target_.parameters(), "the target network");
  loaded.adam_.set_steps(r.Get<std::int64_t>());
  r.GetArrayInto(loaded.adam_.first_moment(), "Adam's first moment");
  r.GetArrayInto(loaded.adam_.second_moment(), "Adam's second moment");
  if (r.Get<std::uint8_t>() != 0) {
    ReplayMemory& replay = loaded.replay_;
    const int size = r.Get<int>();
    const int head = r.Get<int>();
    const auto pushes = r.Get<std::int64_t>();
    if (size < 0 || size > replay.capacity() || head < 0 || head >= replay.capacity() ||
        pushes < size) {
      r.Fail("corrupted (replay memory cursor out of range)");
    }
    const auto n = static_cast<std::size_t>(size);
    const auto dim = static_cast<std::size_t>(state_dim_);
    r.GetArrayInto(std::span<float>(replay.mutable_states().data(), n * dim), "replay states");
    r.GetArrayInto(std::span<float>(replay.mutable_next_states().data(), n * dim),
                   "replay next states");
    r.GetArrayInto(std::span<int>(replay.mutable_actions()).first(n), "replay actions");
    r.GetArrayInto(std::span<float>(replay.mutable_rewards()).first(n), "replay rewards");
    r.GetArrayInto(std::span<std::uint8_t>(replay.mutable_dones()).first(n), "replay dones");
    replay.SetCursor(size, head, pushes);
  }
  loaded.extra_ = r.GetString();
  if (r.remaining() != 0) r.Fail("corrupted (unexpected bytes after the last field)");
  *this = std::move(loaded);
}

}  // namespace agent
