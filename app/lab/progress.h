#pragma once
/// Progress reporting for long work: a one-line bar redrawn in place on a terminal, plain periodic
/// log lines otherwise (CI, pipes, files).

#include <chrono>
#include <string>

namespace app::lab {

struct ProgressConfig {
  /// Seconds between plain log lines when stderr is not a terminal. Range (0, 3600].
  double log_interval_s = 10.0;
  /// Seconds between redraws of the terminal bar. Range (0, 10].
  double redraw_interval_s = 0.2;
};

class Progress {
 public:
  /// `total` is the work's size in `unit`s (attempts, cycles, steps); 0 when unknown.
  Progress(std::string label, long long total, std::string unit, ProgressConfig config = {});
  /// Reports `done` units and a free-form status (e.g. "completion 0.85  ε 0.12  3.1k steps/s").
  void Update(long long done, const std::string& status);
  /// Draws the final state (`done` units) and ends the line.
  void Finish(long long done, const std::string& status);

 private:
  void Draw(long long done, const std::string& status, bool final);

  std::string label_;
  long long total_;
  std::string unit_;
  ProgressConfig config_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace app::lab
