#pragma once
/// The search space of `gaitlab tune` (docs/tuning.md): which experiment keys a study chooses, each
/// with a distribution, and how the study searches (the tuning seeds, the sampler, the pruner).
///
///     seeds: [1, 2, 3]            # tuning seeds: the objective is the worst one's score
///     pruner: median
///     params:
///       reward.torque_balance: {uniform: [0, 1]}
///       dqn.lr: {log_uniform: [1.0e-4, 3.0e-3]}
///       train.torque_ramp_attempts: {int: [0, 300]}
///       train.torque_start: {categorical: [always, accurate]}
///
/// A space is checked like an experiment file, against the experiment it tunes: an unknown key
/// (a setting or a parameter) is named with a "did you mean", and every bound or choice is applied
/// to that experiment with the loader's own checks, so a bound outside the key's declared range is
/// refused with the range. Every mistake is reported together, with the file and line.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/lab/experiment.h"
#include "base/fields.h"

namespace app::lab {

/// How a study searches (a space file's top-level keys besides `params` and `description`).
struct TuneSettings {
  /// Issue 23's tuning seeds: the objective is the worst of their validation scores.
  std::vector<int> seeds{1, 2, 3};
  /// The best trial's `gaitlab run`; never a tuning seed (a study asking for one is refused).
  std::vector<int> report_seeds{101, 102, 103, 104, 105, 106, 107, 108, 109, 110};
  std::string sampler{"tpe"};
  /// The sampler's seed; each trial's draws derive from it and the trial's number (docs/tuning.md).
  int sampler_seed{1};
  /// Trials TPE draws at random before it models the results.
  int startup_trials{5};
  std::string pruner{"median"};
  /// Greedy evaluations (train.eval_every_attempts apart) a trial runs before it may be pruned;
  /// successive halving's minimum resource.
  int pruner_min_evaluations{2};
  /// A worker records that it lives this often; a trial whose worker was silent for three times
  /// as long is marked failed by the next worker (a killed worker's trial).
  double heartbeat_s{10.0};
  /// What a trial maximises (docs/tuning.md): `tracking`, the worst seed's validation score
  /// (completion, then rms); `torque_balance`, the worst seed's validation torque-difference
  /// reduction against the same seed trained without the term (reward.torque_balance 0), a seed
  /// whose validation completion is below min_completion scoring below every one that is not.
  std::string objective{"tracking"};
  /// torque_balance: the validation completion a seed must reach for its reduction to count.
  double min_completion{1.0};

  template <class V>
  void Describe(V& v) {
    using base::Range;
    constexpr double kMaxSeed = 2147483647.0;
    v.Field("seeds", seeds, "", Range::Closed(0, kMaxSeed),
            "tuning seeds: a trial trains once per seed and scores the worst", base::Count{1, 100});
    v.Field("report_seeds", report_seeds, "", Range::Closed(0, kMaxSeed),
            "seeds of the best trial's report run (none may be a tuning seed)",
            base::Count{1, 1000});
    v.Choice("sampler", sampler, {"tpe", "random"},
             "Optuna's TPE sampler, or independent uniform draws per trial");
    v.Field("sampler_seed", sampler_seed, "", Range::Closed(0, kMaxSeed),
            "seed of the sampler's draws (with the trial's number)");
    v.Field("startup_trials", startup_trials, "1", Range::Closed(0, 1e6),
            "TPE: random trials before the model");
    v.Choice("pruner", pruner, {"median", "successive_halving", "none"},
             "stops a trial whose validation score is below the median of earlier trials' at the "
             "same evaluation, or by successive halving, or never");
    v.Field("pruner_min_evaluations", pruner_min_evaluations, "1", Range::Closed(1, 1e6),
            "greedy evaluations a trial runs before it may be pruned");
    v.Field("heartbeat_s", heartbeat_s, "s", Range::Closed(0.5, 3600),
            "worker heartbeat; a trial silent for 3 heartbeats is marked failed");
    v.Choice("objective", objective, {"tracking", "torque_balance"},
             "tracking: the worst seed's validation completion − rms/10 m; torque_balance: the "
             "worst seed's validation torque-difference reduction against the seed without the "
             "term, constrained by min_completion");
    v.Field("min_completion", min_completion, "1", Range::Closed(0, 1),
            "torque_balance: the validation completion a seed must reach (below it, the seed "
            "scores under every seed that reaches it)");
  }
};

/// One key the study chooses.
struct TuneParam {
  std::string key;           ///< an experiment key, `dqn.lr`
  std::string distribution;  ///< uniform | log_uniform | int | categorical
  double low = 0.0;          ///< uniform, log_uniform, int: the closed range drawn from
  double high = 0.0;
  std::vector<std::string> choices;  ///< categorical: the values as YAML scalars
  int line = 0;                      ///< where the space file names it
};

struct TuneSpace {
  std::string file;
  std::string description;
  TuneSettings settings;
  std::vector<TuneParam> params;  ///< in the file's order
};

/// The schema of the space's settings (docs/tuning.md lists its keys).
const schema::Schema<TuneSettings>& TuneSettingsSchema();

/// Reads and checks a space file against `base` (the experiment it tunes).
/// @throws schema::ConfigError listing every mistake, each with file, line and key.
TuneSpace LoadTuneSpace(const std::string& path, const ExperimentConfig& base);

/// What a study searches, as the tuning driver and the study record it: the tuning seeds, the
/// sampler, the pruner and the parameters, plain data. Two spaces that search alike give the same
/// JSON (the file's name, description, report_seeds and heartbeat_s are left out: they change no
/// trial).
nlohmann::json TuneSpaceJson(const TuneSpace& space);

}  // namespace app::lab
