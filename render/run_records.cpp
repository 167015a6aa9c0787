#include "render/run_records.h"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "render/csv.h"

namespace render {
namespace {

using Row = CsvReader::Row;

bool IsStance(const Row& r) {
  const std::string& phase = r.Text("phase");
  if (phase == "stance") return true;
  if (phase == "swing") return false;
  throw std::runtime_error(r.Where("phase") + ": '" + phase + "' is neither swing nor stance");
}

int AsInt(double v) {
  return std::isfinite(v) ? static_cast<int>(std::lround(v)) : 0;
}

// Hip, knee, ankle and endpoint in W.
std::array<Point2, 4> Joints(const Row& r) {
  static constexpr std::array<const char*, 4> kPoints{"hip", "knee", "ankle", "ee"};
  std::array<Point2, 4> joints;
  for (int j = 0; j < 4; ++j) {
    const std::string point = kPoints[j];
    joints[j] = {r.Number(point + "_x_m"), r.Number(point + "_y_m")};
  }
  return joints;
}

// The ramp columns shared by eval.csv and gait.csv.
RampShape Ramp(const Row& r) {
  return {r.Number("ramp_x0_m"), r.Number("ramp_base_m"), r.Number("ramp_height_m"),
          r.Number("ramp_run_m")};
}

}  // namespace

std::array<Point2, 4> RampShape::Corners() const {
  return {Point2{x0_m, 0.0}, Point2{x0_m + base_m, 0.0}, Point2{x0_m + base_m - run_m, height_m},
          Point2{x0_m + run_m, height_m}};
}

std::vector<EvalStep> ReadEvalCsv(const std::string& path) {
  return CsvReader::Read(path).MapRows([](const Row& r) {
    return EvalStep{.cycle = AsInt(r.Number("cycle")),
                    .step = AsInt(r.Number("step")),
                    .t_s = r.Number("t_s"),
                    .stance = IsStance(r),
                    .target_W = {r.Number("target_x_m"), r.Number("target_y_m")},
                    .joints_W = Joints(r),
                    .ground_offset_m = r.Number("ground_offset_m"),
                    .tau_nm = {r.Number("tau1_nm"), r.Number("tau2_nm"), r.Number("tau3_nm")},
                    .path_err_m = r.Number("path_err_m"),
                    .ramp = Ramp(r)};
  });
}

std::vector<GaitPoint> ReadGaitCsv(const std::string& path) {
  return CsvReader::Read(path).MapRows([](const Row& r) {
    return GaitPoint{.cycle = AsInt(r.Number("cycle")),
                     .point = AsInt(r.Number("point")),
                     .p_W = {r.Number("x_m"), r.Number("y_m")},
                     .stance = IsStance(r),
                     .ground_offset_m = r.Number("ground_offset_m"),
                     .ramp = Ramp(r)};
  });
}

std::vector<TrainAttempt> ReadTrainCsv(const std::string& path) {
  const CsvReader table = CsvReader::Read(path);
  // Optional: a run folder written before the column existed draws without it.
  const bool has_rms = table.Has("eval_rms_mm");
  return table.MapRows([has_rms](const Row& r) {
    const double total = r.Number("total_steps");
    return TrainAttempt{.attempt = AsInt(r.Number("attempt")),
                        .total_steps = std::isfinite(total) ? std::llround(total) : 0,
                        .points_reached = AsInt(r.Number("points_reached")),
                        .points_per_cycle = AsInt(r.Number("points_per_cycle")),
                        .completed = r.Number("completed") > 0.5,
                        .episode_return = r.Number("return"),
                        .epsilon = r.Number("epsilon"),
                        .loss = r.Number("loss"),
                        .eval_completion = r.Number("eval_completion"),
                        .eval_rms_mm = has_rms ? r.Number("eval_rms_mm") : kNaN};
  });
}

RunSummary ReadSummaryJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the file");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) throw std::runtime_error(path + ": expected a JSON object");
  RunSummary s;
  auto number = [&](const char* key, double& out) {
    if (!j.contains(key) || j[key].is_null()) return;
    if (!j[key].is_number()) throw std::runtime_error(path + ": key '" + key + "' is not a number");
    out = j[key].get<double>();
  };
  if (!j.contains("cycles_to_converge")) {
    throw std::runtime_error(path + ": missing key 'cycles_to_converge' (null if never)");
  }
  const auto& c = j["cycles_to_converge"];
  if (c.is_number()) {
    s.cycles_to_converge = c.get<int>();
  } else if (!c.is_null()) {
    throw std::runtime_error(path + ": key 'cycles_to_converge' must be a number or null");
  }
  if (j.contains("name") && j["name"].is_string()) s.name = j["name"].get<std::string>();
  number("tracking_rms_mm", s.tracking_rms_mm);
  number("torque_diff_nm", s.torque_diff_nm);
  number("completion_rate", s.completion_rate);
  number("load_kg", s.load_kg);
  return s;
}

}  // namespace render
