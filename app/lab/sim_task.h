#pragma once
/// The simulated limb and tracking env of an experiment, and the seeds its training and evaluations
/// draw from (the streams of RunSeed, docs/design.md §10).

#include <cstdint>
#include <memory>
#include <optional>

#include "app/lab/experiment.h"
#include "sim2d/plant.h"
#include "sim2d/tracking_env.h"
#include "sim2d/wire_model.h"

namespace app::lab {

/// The wire the experiment's motors speak (the protocol hw::MakeMotorProtocol picks for real.bus
/// and the motor section): what every plant of the experiment quantises through.
std::shared_ptr<const sim2d::WireModel> MotorWire(const ExperimentConfig& config);

/// Builds the simulated limb (the plant of `sim.engine`, on MotorWire) and the tracking env of
/// `config`; the env's generator and the sensors' noise are seeded from `seed`.
struct SimTask {
  SimTask(const ExperimentConfig& config, std::uint64_t seed);
  const std::unique_ptr<sim2d::Plant> plant;
  sim2d::TrackingEnv env;
};

/// The experiment as its evaluations run it: every episode starts from a home posture drawn within
/// eval.home_spread_deg.
ExperimentConfig ForEvaluation(const ExperimentConfig& config);

/// The seed of the final evaluation's env (ramp and posture draws, sensor noise).
std::uint64_t EvalSeed(const ExperimentConfig& config);
/// The seed of the validation episodes that choose the best policy during training.
std::uint64_t ValidationSeed(const ExperimentConfig& config);
/// The seed of the validation suite's condition number `condition` (train.select_on: suite).
std::uint64_t ValidationSuiteSeed(const ExperimentConfig& config, int condition);
/// The seed of the finalists' second grade in the validation suite's condition `condition`
/// (train.finalists).
std::uint64_t FinalistSeed(const ExperimentConfig& config, int condition);
/// The seed of the test suite's condition number `condition`.
std::uint64_t SuiteSeed(const ExperimentConfig& config, int condition);
/// The plant of training attempt `attempt` (1-based): randomize's draws from its ranges narrowed to
/// `width` (RandomizeConfig::Narrowed; 1: the full ranges), from a generator seeded by the run's
/// seed and the attempt's number alone, so a resumed run draws the same.
sim2d::PlantVariation AttemptVariation(const ExperimentConfig& config, int attempt, double width);
/// Which of `remembered` > 0 hard plants training attempt `attempt` replays, if it does (with
/// train.hard_plant_probability), drawn like AttemptVariation from the seed and the attempt alone.
std::optional<int> AttemptHardPlant(const ExperimentConfig& config, int attempt, int remembered);
/// The gait of training attempt `attempt` (1-based) within train.gait_*'s spread, drawn like
/// AttemptVariation from the run's seed and the attempt's number alone.
sim2d::GaitConfig AttemptGait(const ExperimentConfig& config, int attempt);

}  // namespace app::lab
