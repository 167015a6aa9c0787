#pragma once
/// The figures of a sweep across seeds (docs/design.md §6): learning curves with the interval of
/// their mean, and the performance profile of completion that shows the tails a mean hides. Each
/// is written in every render.format (the path's extension replaced by .png, .svg, .pdf), each
/// file atomically. Labels from the caller are shown verbatim.

#include <string>
#include <vector>

#include "render/plot_style.h"
#include "render/run_records.h"

namespace render {

/// One condition of a sweep (a variant's values but the seed) and its seeds' training logs.
struct SweepCondition {
  std::string label;
  std::vector<std::vector<TrainAttempt>> seeds;  ///< one train.csv per seed
};
/// Learning curves across seeds against the environment steps: for each condition the mean over
/// its seeds and a band of the 95 % interval of that mean (Student's t with n − 1 degrees of
/// freedom; no band for one seed), of the training completion (moving mean of `window` attempts),
/// of the greedy evaluations' completion and, when the logs have it, of their tracking rms. A
/// condition's curves end where its shortest seed ends, so every point averages all its seeds.
/// @throws std::invalid_argument when there is no condition, a condition has no seed, a seed no
/// attempt, or window < 1; std::runtime_error on a write error.
void DrawSweepLearningCurves(const std::vector<SweepCondition>& conditions, int window,
                             const std::string& out, const PlotStyle& style = {});

/// One method or condition of a performance profile and the completion rate of each of its runs
/// (seed × condition: every run counts once).
struct ProfileSeries {
  std::string label;
  std::vector<double> completions;  ///< each in [0, 1]; NaN runs are left out
};
/// The performance profile (Agarwal et al. 2021): for each series, the share of its runs whose
/// completion is at least c, against c from 0 to 1, a step curve; a dashed line at `target`
/// (NaN: none). Unlike a mean it shows the tail: the worst run is where a curve leaves 1.
/// @throws std::invalid_argument when there is no series or a completion lies outside [0, 1];
/// std::runtime_error on a write error.
void DrawPerformanceProfile(const std::vector<ProfileSeries>& series, const std::string& out,
                            double target = kNaN, const PlotStyle& style = {});

/// One point of a sweep curve: the mean over seeds and its 95 % interval (NaN for one seed).
struct MeanInterval {
  double mean = kNaN;
  double lo = kNaN;
  double hi = kNaN;
  int n = 0;
};
/// The mean of the finite values and the 95 % interval of that mean, mean ± t(0.975, n − 1) s/√n.
MeanInterval MeanWithInterval(const std::vector<double>& values);
/// The share of values at least c: the performance profile at c (NaN values left out).
double ShareAtLeast(const std::vector<double>& values, double c);

}  // namespace render
