#pragma once
/// The Deep Q-Network learner: ε-greedy acting, n-step returns into a replay memory, (Double) DQN
/// updates with a Huber loss and Adam on a learning-rate schedule, a target network synced by
/// Polyak averaging or hard copies, an optional weight average that acts greedily, and checkpoints.
///
/// One environment step reads, top to bottom:
///   a = dqn.Act(s);  …step the environment…;  dqn.Remember(s, a, r, s_next, terminal, truncated);
///   loss = dqn.Learn();
/// `terminal` means the MDP ended (the TD target drops the bootstrap term); `truncated` that the
/// episode ends without that (a time limit, or a chain of cycles the caller stops): the targets
/// bootstrap from s_next. Either way the next Remember starts a new episode.

#include <cstdint>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "agent/adam.h"
#include "agent/checkpoint.h"
#include "agent/dqn_config.h"
#include "agent/exploration.h"
#include "agent/lr_schedule.h"
#include "agent/mlp.h"
#include "agent/n_step.h"
#include "agent/replay_memory.h"

namespace agent {

class Dqn {
 public:
  using Network = Mlp<float>;

  /// A learner for states of `state_dim` floats and `num_actions` discrete actions; every random
  /// draw (initial weights, exploration, replay sampling) comes from one generator seeded by
  /// `seed`.
  /// @throws std::invalid_argument on a bad config or a non-positive dimension.
  Dqn(int state_dim, int num_actions, const DqnConfig& config, std::uint64_t seed);

  /// ε-greedy action: uniform with probability epsilon(), else argmax_a Q(state, a) of the online
  /// network (which explores; the average, if any, only acts greedily).
  int Act(std::span<const float> state);
  /// argmax_a Q(state, a) of greedy() (the lowest index on ties). Not thread-safe: it reuses a
  /// workspace.
  int ActGreedy(std::span<const float> state) const;
  /// Q(state, ·) of greedy().
  std::vector<float> QValues(std::span<const float> state) const;

  /// Adds one step of the current episode and counts one environment step (the ε and learning
  /// rate schedules run on these). The replay memory receives it as part of an n-step transition
  /// (agent/n_step.h): n steps later, or at the episode's end, `terminal` or `truncated`.
  void Remember(std::span<const float> s, int action, float reward, std::span<const float> s_next,
                bool terminal, bool truncated);
  /// Ends the current episode as truncated after the last Remember (a caller that let an episode
  /// go on, then stopped it): the held steps reach the replay memory, bootstrapping from the state
  /// the last step returned. Counts no environment step; nothing happens when nothing is held.
  void EndEpisode();
  /// Runs the learning steps that are due after the latest Remember (learning_starts, train_every,
  /// gradient_steps) and the target sync; returns the mean loss of the updates it ran, or NaN if
  /// none ran. Calling it twice after one Remember runs nothing the second time.
  float Learn();

  /// ε at the current environment step.
  double epsilon() const { return schedule_.Value(env_steps_); }
  /// The learning rate at the current environment step.
  double learning_rate() const { return lr_schedule_.Value(env_steps_); }
  std::int64_t env_steps() const { return env_steps_; }
  /// Learning steps (gradient updates) run so far.
  std::int64_t updates() const { return updates_; }
  int state_dim() const { return state_dim_; }
  int num_actions() const { return num_actions_; }
  const DqnConfig& config() const { return config_; }
  const ReplayMemory& replay() const { return replay_; }
  const Network& online() const { return online_; }
  const Network& target() const { return target_; }
  /// The network that acts greedily: the weight average when dqn.average_tau > 0, else online().
  const Network& greedy() const { return averaged_ ? *averaged_ : online_; }
  /// Steps held back for their n-step returns.
  const NStepAccumulator& n_step() const { return n_step_; }

  /// Writes a checkpoint atomically (agent/checkpoint.h): the config and shape, both networks,
  /// Adam's moments, the step counters, the generator's state, the replay memory if
  /// `include_replay`, and the caller's opaque `extra` blob; CRC-32 protected.
  /// @throws CheckpointError if the file cannot be written.
  void Save(const std::string& path, bool include_replay, const std::string& extra = {}) const;
  /// Loads a checkpoint written by Save, with the config and shape stored in it.
  /// @throws CheckpointError naming the file and the fault (missing, truncated, corrupted, wrong
  /// version, wrong shape).
  static Dqn Load(const std::string& path);
  /// Loads a checkpoint into this learner, whose shape (state_dim, num_actions, hidden) the file
  /// must match; everything else, the config included, comes from the file.
  /// @throws CheckpointError as Load, and with "wrong network shape" if the shapes differ.
  void Restore(const std::string& path);
  /// The `extra` blob of the last Load or Restore (empty otherwise).
  const std::string& extra() const { return extra_; }

 private:
  // argmax_a Q(state, a) of `network` (the lowest index on ties).
  int ArgmaxQ(const Network& network, std::span<const float> state) const;
  // One gradient step on a sampled batch; returns its loss.
  float Update();
  void SyncTarget();
  void UpdateAverage();
  // Takes the state of a checkpoint of this learner's shape; `what` names the file in errors.
  void Assign(const DqnCheckpoint& checkpoint, const std::string& what);

  int state_dim_;
  int num_actions_;
  DqnConfig config_;
  EpsilonSchedule schedule_;
  LearningRateSchedule lr_schedule_;
  std::mt19937_64 rng_;
  Network online_;
  Network target_;
  std::optional<Network> averaged_;  // when config_.average_tau > 0
  Adam<float> adam_;
  NStepAccumulator n_step_;
  ReplayMemory replay_;
  std::int64_t env_steps_ = 0;
  std::int64_t updates_ = 0;
  std::int64_t last_learn_step_ = -1;  // env_steps_ at the last Learn, so a second call is a no-op
  std::string extra_;

  // Preallocated batch buffers and workspaces: a learning step allocates nothing.
  Network::Matrix s_, s_next_;
  std::vector<int> indices_, actions_, next_actions_;
  std::vector<float> rewards_, dones_, discounts_, next_values_, targets_, grad_q_, gradient_;
  // ws_next_: the network that picks a* on s' (online for Double DQN, else target).
  Network::Workspace ws_online_, ws_next_, ws_target_next_;
  mutable Network::Workspace ws_act_;
};

}  // namespace agent
