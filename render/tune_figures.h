#pragma once
/// The figures of a tuning study (gaitlab tune, docs/tuning.md): its optimisation history and its
/// parameters' importance. Written in every render.format (the path's extension replaced by .png,
/// .svg, .pdf), each file atomically, in the style of every other figure. Labels are verbatim.

#include <string>
#include <vector>

#include "render/plot_style.h"
#include "render/run_records.h"

namespace render {

/// One finished trial of a study: its number and its objective (a pruned trial's: the last value
/// it reported before the pruner stopped it).
struct TrialPoint {
  int number = 0;
  double value = kNaN;
  bool pruned = false;
};
/// The optimisation history: every trial's objective against its number (completed trials filled,
/// pruned ones hollow) and the best completed value so far as a step line (`maximize`: the
/// highest). NaN values are left out.
/// @throws std::invalid_argument when no trial has a finite value; std::runtime_error on a write
/// error.
void DrawOptimizationHistory(const std::vector<TrialPoint>& trials, bool maximize,
                             const std::string& y_label, const std::string& out,
                             const PlotStyle& style = {});

}  // namespace render
