#include "agent/dqn.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "agent/td_loss.h"
#include "base/demand.h"

namespace agent {
namespace {

const DqnConfig& Checked(const DqnConfig& config, int state_dim, int num_actions) {
  base::Check(config, "dqn");
  if (state_dim <= 0) {
    throw std::invalid_argument("agent::Dqn: state_dim = " + std::to_string(state_dim) +
                                " must be positive");
  }
  if (num_actions <= 0) {
    throw std::invalid_argument("agent::Dqn: num_actions = " + std::to_string(num_actions) +
                                " must be positive");
  }
  const std::uint64_t replay_bytes = ReplayMemory::BytesPerTransition(state_dim) *
                                     static_cast<std::uint64_t>(config.replay_capacity);
  if (replay_bytes > kMaxReplayBytes) {
    throw std::invalid_argument(
        "agent::Dqn: a replay memory of " + std::to_string(config.replay_capacity) +
        " transitions takes " + std::to_string(replay_bytes >> 20) +
        " MiB, more than the limit of " + std::to_string(kMaxReplayBytes >> 20) + " MiB");
  }
  return config;
}

EpsilonSchedule MakeSchedule(const DqnConfig& c) {
  const EpsilonDecay decay =
      c.epsilon_decay == "exponential" ? EpsilonDecay::kExponential : EpsilonDecay::kLinear;
  return {decay, c.epsilon_start, c.epsilon_end, c.epsilon_decay_steps};
}

LearningRateSchedule MakeLrSchedule(const DqnConfig& c) {
  const LrDecay decay = c.lr_schedule == "linear"   ? LrDecay::kLinear
                        : c.lr_schedule == "cosine" ? LrDecay::kCosine
                                                    : LrDecay::kConstant;
  return {decay, c.lr, c.lr_end, c.lr_decay_steps};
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

}  // namespace

Dqn::Dqn(int state_dim, int num_actions, const DqnConfig& config, std::uint64_t seed)
    : state_dim_(state_dim),
      num_actions_(num_actions),
      config_(Checked(config, state_dim, num_actions)),
      schedule_(MakeSchedule(config_)),
      lr_schedule_(MakeLrSchedule(config_)),
      rng_(seed),
      online_(state_dim, config_.hidden, num_actions),
      target_(state_dim, config_.hidden, num_actions),
      adam_(online_.num_parameters(), MakeAdamOptions(config_)),
      n_step_(config_.n_step, config_.gamma, state_dim),
      replay_(config_.replay_capacity, state_dim) {
  online_.InitializeHe(rng_);
  std::copy(online_.parameters().begin(), online_.parameters().end(), target_.parameters().begin());
  if (config_.average_tau > 0) averaged_ = online_;  // the average starts at θ
  const int batch = config_.batch_size;
  s_.resize(state_dim, batch);
  s_next_.resize(state_dim, batch);
  indices_.resize(batch);
  actions_.resize(batch);
  next_actions_.resize(batch);
  rewards_.resize(batch);
  dones_.resize(batch);
  discounts_.resize(batch);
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
  return explore ? random_action : ArgmaxQ(online_, state);
}

int Dqn::ActGreedy(std::span<const float> state) const {
  return ArgmaxQ(greedy(), state);
}

int Dqn::ArgmaxQ(const Network& network, std::span<const float> state) const {
  GAITLAB_DEMAND(static_cast<int>(state.size()) == state_dim_);
  const auto& q =
      network.Forward(Eigen::Map<const Network::Matrix>(state.data(), state_dim_, 1), ws_act_);
  Eigen::Index best = 0;
  q.col(0).maxCoeff(&best);
  return static_cast<int>(best);
}

std::vector<float> Dqn::QValues(std::span<const float> state) const {
  GAITLAB_DEMAND(static_cast<int>(state.size()) == state_dim_);
  const auto& q =
      greedy().Forward(Eigen::Map<const Network::Matrix>(state.data(), state_dim_, 1), ws_act_);
  return {q.data(), q.data() + num_actions_};
}

void Dqn::Remember(std::span<const float> s, int action, float reward,
                   std::span<const float> s_next, bool terminal, bool truncated) {
  GAITLAB_DEMAND(action >= 0 && action < num_actions_);
  n_step_.Add(s, action, reward, s_next, terminal, truncated, [this](const NStepTransition& t) {
    replay_.Push(t.s, t.action, t.reward, t.s_next, t.terminal, t.discount);
  });
  ++env_steps_;
}

void Dqn::EndEpisode() {
  n_step_.Truncate([this](const NStepTransition& t) {
    replay_.Push(t.s, t.action, t.reward, t.s_next, t.terminal, t.discount);
  });
}

float Dqn::Learn() {
  if (env_steps_ == last_learn_step_) return std::numeric_limits<float>::quiet_NaN();
  last_learn_step_ = env_steps_;
  const bool due = env_steps_ >= config_.learning_starts && replay_.size() >= config_.batch_size &&
                   env_steps_ % config_.train_every == 0;
  if (!due) return std::numeric_limits<float>::quiet_NaN();
  adam_.set_lr(learning_rate());
  double loss_sum = 0;
  for (int k = 0; k < config_.gradient_steps; ++k) {
    loss_sum += Update();
    ++updates_;
    SyncTarget();
    UpdateAverage();
  }
  return static_cast<float>(loss_sum / config_.gradient_steps);
}

float Dqn::Update() {
  const auto batch = static_cast<Eigen::Index>(config_.batch_size);
  // Sample
  replay_.SampleIndices(rng_, indices_);
  replay_.Gather(indices_, s_, actions_, rewards_, s_next_, dones_, discounts_);

  // TD target: r + γ_k(1 − done) · Q_target(s', a*), a* = argmax Q_online(s', ·) for Double DQN,
  // argmax Q_target(s', ·) otherwise; r is the k-step return and γ_k = γ^k (agent/n_step.h).
  // Double DQN needs only a*'s value of the target network.
  const Network& chooser = config_.double_dqn ? online_ : target_;
  chooser.ForwardMax(s_next_, ws_next_, next_actions_, next_values_);
  if (config_.double_dqn) {
    const Network::Vector& q_target = target_.ForwardRows(s_next_, next_actions_, ws_target_next_);
    std::copy(q_target.begin(), q_target.end(), next_values_.begin());
  }
  for (Eigen::Index b = 0; b < batch; ++b) {
    targets_[b] = rewards_[b] + discounts_[b] * (1.0f - dones_[b]) * next_values_[b];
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

void Dqn::UpdateAverage() {
  if (!averaged_) return;
  const auto n = static_cast<Eigen::Index>(online_.num_parameters());
  Eigen::Map<const Eigen::VectorXf> theta(online_.parameters().data(), n);
  Eigen::Map<Eigen::VectorXf> theta_average(averaged_->parameters().data(), n);
  const auto tau = static_cast<float>(config_.average_tau);
  theta_average = (1.0f - tau) * theta_average + tau * theta;
}

void Dqn::Save(const std::string& path, bool include_replay, const std::string& extra) const {
  DqnCheckpoint c;
  c.state_dim = state_dim_;
  c.num_actions = num_actions_;
  c.config = config_;
  c.env_steps = env_steps_;
  c.updates = updates_;
  c.last_learn_step = last_learn_step_;
  std::ostringstream rng_text;
  rng_text << rng_;
  c.rng_state = rng_text.str();
  c.online.assign(online_.parameters().begin(), online_.parameters().end());
  c.target.assign(target_.parameters().begin(), target_.parameters().end());
  if (averaged_) c.averaged.assign(averaged_->parameters().begin(), averaged_->parameters().end());
  c.adam_steps = adam_.steps();
  c.adam_first_moment.assign(adam_.first_moment().begin(), adam_.first_moment().end());
  c.adam_second_moment.assign(adam_.second_moment().begin(), adam_.second_moment().end());
  c.held = {n_step_.held_states(), n_step_.held_actions(), n_step_.held_rewards(),
            n_step_.held_next()};
  if (include_replay) {
    const auto n = static_cast<std::size_t>(replay_.size());
    const auto values = n * static_cast<std::size_t>(state_dim_);
    ReplayRecord& r = c.replay.emplace();
    r.size = replay_.size();
    r.head = replay_.head();
    r.pushes = replay_.pushes();
    r.states.assign(replay_.states().data(), replay_.states().data() + values);
    r.next_states.assign(replay_.next_states().data(), replay_.next_states().data() + values);
    r.actions.assign(replay_.actions().begin(), replay_.actions().begin() + n);
    r.rewards.assign(replay_.rewards().begin(), replay_.rewards().begin() + n);
    r.dones.assign(replay_.dones().begin(), replay_.dones().begin() + n);
    r.discounts.assign(replay_.discounts().begin(), replay_.discounts().begin() + n);
  }
  c.extra = extra;
  WriteCheckpoint(path, c);
}

Dqn Dqn::Load(const std::string& path) {
  const std::string what = "checkpoint '" + path + "'";
  const DqnCheckpoint c = ReadCheckpoint(path);
  std::optional<Dqn> dqn;
  try {
    dqn.emplace(c.state_dim, c.num_actions, c.config, 0);
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(what + ": corrupted (" + e.what() + ")");
  }
  dqn->Assign(c, what);
  return std::move(*dqn);
}

void Dqn::Restore(const std::string& path) {
  const std::string what = "checkpoint '" + path + "'";
  const DqnCheckpoint c = ReadCheckpoint(path);
  if (c.state_dim != state_dim_ || c.num_actions != num_actions_ ||
      c.config.hidden != config_.hidden) {
    throw CheckpointError(what + ": wrong network shape (the file holds " +
                          ShapeString(c.state_dim, c.config.hidden, c.num_actions) +
                          ", this agent is " +
                          ShapeString(state_dim_, config_.hidden, num_actions_) + ")");
  }
  // Read into a fresh learner of the file's config so a failure half-way leaves *this untouched.
  std::optional<Dqn> fresh;
  try {
    fresh.emplace(state_dim_, num_actions_, c.config, 0);
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(what + ": corrupted (" + e.what() + ")");
  }
  Dqn& loaded = *fresh;
  loaded.Assign(c, what);
  *this = std::move(loaded);
}

void Dqn::Assign(const DqnCheckpoint& c, const std::string& what) {
  // ReadCheckpoint has checked every array against the stored shape, which is this learner's.
  GAITLAB_DEMAND(c.online.size() == online_.parameters().size());
  env_steps_ = c.env_steps;
  updates_ = c.updates;
  last_learn_step_ = c.last_learn_step;
  std::istringstream rng_text(c.rng_state);
  rng_text >> rng_;
  if (!rng_text) throw CheckpointError(what + ": corrupted (unreadable generator state)");
  std::copy(c.online.begin(), c.online.end(), online_.parameters().begin());
  std::copy(c.target.begin(), c.target.end(), target_.parameters().begin());
  if (averaged_) std::copy(c.averaged.begin(), c.averaged.end(), averaged_->parameters().begin());
  adam_.set_steps(c.adam_steps);
  std::copy(c.adam_first_moment.begin(), c.adam_first_moment.end(), adam_.first_moment().begin());
  std::copy(c.adam_second_moment.begin(), c.adam_second_moment.end(),
            adam_.second_moment().begin());
  n_step_.Restore(c.held.states, c.held.actions, c.held.rewards, c.held.next);
  if (c.replay) {
    const ReplayRecord& r = *c.replay;
    replay_.Allocate();
    std::copy(r.states.begin(), r.states.end(), replay_.mutable_states().data());
    std::copy(r.next_states.begin(), r.next_states.end(), replay_.mutable_next_states().data());
    std::copy(r.actions.begin(), r.actions.end(), replay_.mutable_actions().begin());
    std::copy(r.rewards.begin(), r.rewards.end(), replay_.mutable_rewards().begin());
    std::copy(r.dones.begin(), r.dones.end(), replay_.mutable_dones().begin());
    std::copy(r.discounts.begin(), r.discounts.end(), replay_.mutable_discounts().begin());
    replay_.SetCursor(r.size, r.head, r.pushes);
  }
  extra_ = c.extra;
}

}  // namespace agent
