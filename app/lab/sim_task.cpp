#include "app/lab/sim_task.h"

#include <random>

#include "hw/motor_protocol.h"
#include "sim2d/engines/engines.h"

namespace app::lab {
namespace {

// The sensors' noise of an env: a stream of the env's own seed (RunSeed gives the run's).
constexpr std::uint64_t kSensorStream = 5;

}  // namespace

std::shared_ptr<const sim2d::WireModel> MotorWire(const ExperimentConfig& config) {
  return hw::MakeMotorProtocol(config.real.bus, config.motor);
}

SimTask::SimTask(const ExperimentConfig& config, std::uint64_t seed)
    : plant(sim2d::engines::MakePlant(config.engine, config.sim, config.limb, config.load,
                                      config.terrain, config.motor, MotorWire(config),
                                      config.sensor)),
      env(*plant, config.limb, config.terrain, config.task, seed) {
  sim2d::PlantVariation nominal;
  nominal.noise_seed = DeriveSeed(seed, kSensorStream);
  plant->SetVariation(nominal);
}

ExperimentConfig ForEvaluation(const ExperimentConfig& config) {
  ExperimentConfig c = config;
  c.task.home_spread_deg = config.eval.home_spread_deg;
  return c;
}

std::uint64_t EvalSeed(const ExperimentConfig& config) {
  return RunSeed(config, SeedStream::kEvaluation);
}

std::uint64_t ValidationSeed(const ExperimentConfig& config) {
  return RunSeed(config, SeedStream::kValidation);
}

std::uint64_t ValidationSuiteSeed(const ExperimentConfig& config, int condition) {
  return RunSeed(config, SeedStream::kValidationSuite, static_cast<std::uint64_t>(condition));
}

std::uint64_t FinalistSeed(const ExperimentConfig& config, int condition) {
  return RunSeed(config, SeedStream::kFinalist, static_cast<std::uint64_t>(condition));
}

std::uint64_t SuiteSeed(const ExperimentConfig& config, int condition) {
  return RunSeed(config, SeedStream::kSuite, static_cast<std::uint64_t>(condition));
}

sim2d::PlantVariation AttemptVariation(const ExperimentConfig& config, int attempt, double width) {
  std::mt19937_64 rng(RunSeed(config, SeedStream::kRandomize, static_cast<std::uint64_t>(attempt)));
  return config.randomize.Narrowed(width).Draw(rng);
}

std::optional<int> AttemptHardPlant(const ExperimentConfig& config, int attempt, int remembered) {
  std::mt19937_64 rng(RunSeed(config, SeedStream::kHardPlant, static_cast<std::uint64_t>(attempt)));
  if (!std::bernoulli_distribution(config.train.hard_plant_probability)(rng)) return std::nullopt;
  return std::uniform_int_distribution<int>(0, remembered - 1)(rng);
}

sim2d::GaitConfig AttemptGait(const ExperimentConfig& config, int attempt) {
  std::mt19937_64 rng(RunSeed(config, SeedStream::kGait, static_cast<std::uint64_t>(attempt)));
  auto draw = [&rng](const std::array<double, 2>& range) {
    return std::uniform_real_distribution<double>(range[0], range[1])(rng);
  };
  const TrainConfig& t = config.train;
  sim2d::GaitConfig gait = config.task.gait;
  gait.stride_m *= draw(t.gait_stride_scale);
  gait.step_height_m *= draw(t.gait_step_height_scale);
  if (gait.type == "cycloid" && std::bernoulli_distribution(t.gait_ellipse_probability)(rng)) {
    gait.type = "ellipse";
  }
  return gait;
}

}  // namespace app::lab
