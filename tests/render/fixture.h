#pragma once
// A synthetic run folder in the documented columns (docs/run-folder.md): the paper's cycloid gait
// (docs/design.md §4), an endpoint that follows it with a small known error, the limb's joints by
// inverse kinematics, smooth torques, and a training log whose completion rises with the attempt
// number.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

namespace render_test {

// Folders made by TempDir, removed when the test program exits.
struct TempDirs {
  std::vector<std::filesystem::path> paths;
  ~TempDirs() {
    std::error_code ec;
    for (const auto& p : paths) std::filesystem::remove_all(p, ec);
  }
};
inline TempDirs& CreatedTempDirs() {
  static TempDirs dirs;
  return dirs;
}

// A fresh folder `gaitlab_render_<name>_<pid>` under the system temp dir. Every test file of one
// program gives its names a prefix of its own, so that no two tests share a folder.
inline std::string TempDir(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path p =
      fs::temp_directory_path() / ("gaitlab_render_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  CreatedTempDirs().paths.push_back(p);
  return p.string();
}

// Copies a figure to GAITLAB_RENDER_LOOK_DIR, when set, as `as` (default: its own file name).
inline void KeepForLook(const std::string& path, const std::string& as = {}) {
  namespace fs = std::filesystem;
  const char* dir = std::getenv("GAITLAB_RENDER_LOOK_DIR");
  if (dir == nullptr) return;
  fs::create_directories(dir);
  fs::copy_file(path, fs::path(dir) / (as.empty() ? fs::path(path).filename() : fs::path(as)),
                fs::copy_options::overwrite_existing);
}

// A figure's PNG width for a style: its width in mm at its dpi.
inline int PngWidth(double width_mm, double dpi) {
  return static_cast<int>(std::lround(width_mm / 25.4 * dpi));
}

struct FixtureOptions {
  int cycles = 2;             // evaluation cycles
  int steps_per_point = 4;    // control steps spent on each gait point
  bool ramp = false;          // a ramp under the second cycle's stance
  bool train = true;          // write train.csv
  int attempts = 240;         // training attempts
  bool converged = true;      // summary.json's cycles_to_converge is a number (else null)
  bool eval_rms = true;       // train.csv has the greedy evaluations' eval_rms_mm column
  double torque_scale = 1.0;  // multiplies the synthetic torques (for comparisons)
};

constexpr double kPi = 3.14159265358979323846;
constexpr double kHip = 0.40, kL1 = 0.20, kL2 = 0.20, kL3 = 0.08;
constexpr double kStride = 0.16, kStepHeight = 0.04, kStanceY = 0.01;
constexpr int kPointsPerCycle = 40, kSwingPoints = 20;
constexpr double kDt = 0.01;
constexpr double kRampX0 = -0.02, kRampBase = 0.10, kRampHeight = 0.03, kRampRun = 0.03;

struct P {
  double x, y;
};

inline double RampSurface(double x) {
  if (x <= kRampX0 || x >= kRampX0 + kRampBase) return 0;
  if (x < kRampX0 + kRampRun) return kRampHeight * (x - kRampX0) / kRampRun;
  if (x > kRampX0 + kRampBase - kRampRun) return kRampHeight * (kRampX0 + kRampBase - x) / kRampRun;
  return kRampHeight;
}

// Gait point i of a cycle (swing first: 1..20 of the cycloid, then stance back).
inline P GaitPointAt(int i, bool ramp, bool* stance) {
  const double x0 = -kStride / 2;
  if (i < kSwingPoints) {
    const double phi = double(i + 1) / kSwingPoints;
    const double lift = ramp ? kRampHeight : 0;
    *stance = false;
    return {x0 + kStride * (2 * kPi * phi - std::sin(2 * kPi * phi)) / (2 * kPi),
            kStanceY + (kStepHeight + lift) * (1 - std::cos(2 * kPi * phi)) / 2};
  }
  const double f = double(i - kSwingPoints + 1) / (kPointsPerCycle - kSwingPoints);
  const double x = x0 + kStride * (1 - f);
  *stance = true;
  return {x, kStanceY + (ramp ? RampSurface(x) : 0)};
}

// Hip, knee, ankle, endpoint for an endpoint at e with the foot pointing straight down.
inline std::vector<P> Joints(P e) {
  const P hip{0, kHip}, ankle{e.x, e.y + kL3};
  const double dx = ankle.x - hip.x, dy = ankle.y - hip.y;
  const double d = std::min(std::hypot(dx, dy), kL1 + kL2 - 1e-9);
  const double a = std::acos((kL1 * kL1 + d * d - kL2 * kL2) / (2 * kL1 * d));
  const double base = std::atan2(dy, dx);
  // Knee forward (positive x) of the hip-ankle line, as a leg bends.
  const P knee{hip.x + kL1 * std::cos(base + a), hip.y + kL1 * std::sin(base + a)};
  return {hip, knee, ankle, e};
}

inline void WriteFixtureRun(const std::string& dir, const FixtureOptions& o = {}) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  std::ofstream gait(fs::path(dir) / "gait.csv");
  std::ofstream eval(fs::path(dir) / "eval.csv");
  gait << "cycle,point,x_m,y_m,phase,ground_offset_m,ramp_x0_m,ramp_base_m,ramp_height_m,"
          "ramp_run_m\n";
  eval << "cycle,step,t_s,phase,point,target_x_m,target_y_m,hip_x_m,hip_y_m,knee_x_m,knee_y_m,"
          "ankle_x_m,ankle_y_m,ee_x_m,ee_y_m,ground_offset_m,path_err_m,q1_rad,q2_rad,q3_rad,"
          "w1_rad_s,w2_rad_s,w3_rad_s,tau1_nm,tau2_nm,tau3_nm,contact,ramp_x0_m,ramp_base_m,"
          "ramp_height_m,ramp_run_m,reached,done,fail_cause\n";
  char line[1024];
  double t = 0, offset_base = 0;
  for (int c = 0; c < o.cycles; ++c) {
    const bool ramp = o.ramp && c == 1;
    const char* ramp_cols = ramp ? "-0.02,0.1,0.03,0.03" : "nan,0.1,0.03,0.03";
    P prev{-kStride / 2, kStanceY};
    int step = 0;
    for (int i = 0; i < kPointsPerCycle; ++i) {
      bool stance = false;
      const P g = GaitPointAt(i, ramp, &stance);
      const double x1 = kStride / 2;
      const double offset = stance ? offset_base + (x1 - g.x) : offset_base;
      std::snprintf(line, sizeof line, "%d,%d,%.9g,%.9g,%s,%.9g,%s\n", c, i, g.x, g.y,
                    stance ? "stance" : "swing", offset, ramp_cols);
      gait << line;
      for (int s = 0; s < o.steps_per_point; ++s) {
        const double f = double(s + 1) / o.steps_per_point;
        // The endpoint lags the target a little and wobbles by a known 1 mm.
        const P e{prev.x + (g.x - prev.x) * f,
                  prev.y + (g.y - prev.y) * f + 0.001 * std::sin(7 * t)};
        const double off = stance ? offset_base + (x1 - e.x) : offset_base;
        const auto j = Joints(e);
        const double tau1 = o.torque_scale * (4 * std::sin(2 * kPi * t / 0.8) + 2);
        const double tau2 = o.torque_scale * (-3 * std::cos(2 * kPi * t / 0.8));
        const double tau3 = o.torque_scale * (stance ? 1.5 : 0.5);
        const bool last = i == kPointsPerCycle - 1 && s == o.steps_per_point - 1;
        std::snprintf(line, sizeof line,
                      "%d,%d,%.9g,%s,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,"
                      "%.9g,0,0,0,0,0,0,%.9g,%.9g,%.9g,0,%s,%d,%d,none\n",
                      c, step, t, stance ? "stance" : "swing", i, g.x, g.y, j[0].x, j[0].y, j[1].x,
                      j[1].y, j[2].x, j[2].y, j[3].x, j[3].y, off, 0.001, tau1, tau2, tau3,
                      ramp_cols, s == o.steps_per_point - 1 ? 1 : 0, last ? 1 : 0);
        eval << line;
        ++step;
        t += kDt;
      }
      prev = g;
    }
    offset_base += kStride;
  }

  if (o.train) {
    std::ofstream train(fs::path(dir) / "train.csv");
    train << "attempt,steps,total_steps,points_reached,points_per_cycle,completed,fail_cause,"
             "return,epsilon,loss,wall_s,eval_completion"
          << (o.eval_rms ? ",eval_rms_mm\n" : "\n");
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    long long total = 0;
    for (int a = 1; a <= o.attempts; ++a) {
      const double p = 1 / (1 + std::exp(-(a - o.attempts * 0.45) / (o.attempts * 0.06)));
      const bool done = o.converged ? (a > o.attempts * 0.7 || u(rng) < p) : u(rng) < p * 0.5;
      const int reached = done ? kPointsPerCycle : int(u(rng) * kPointsPerCycle * (0.3 + 0.7 * p));
      const int steps = reached * 6 + 10;
      total += steps;
      const double eps = std::max(0.05, std::exp(-a / (o.attempts * 0.25)));
      const double loss =
          a < 5 ? NAN : 0.5 * std::exp(-a / (o.attempts * 0.3)) * (0.7 + 0.6 * u(rng));
      const bool ev = a % 25 == 0;
      std::snprintf(line, sizeof line, "%d,%d,%lld,%d,%d,%d,%s,%.9g,%.9g,%.9g,%.9g,%s\n", a, steps,
                    total, reached, kPointsPerCycle, done ? 1 : 0, done ? "none" : "too_far",
                    reached * 1.0 - 5, eps, loss, a * 0.1, ev ? (done ? "1" : "0.5") : "nan");
      std::string row = line;
      if (o.eval_rms) {
        // The greedy evaluations' rms falls from 3 mm as learning goes on.
        row.pop_back();
        row += ev ? "," + std::to_string(0.6 + 2.4 * (1 - p)) + "\n" : ",nan\n";
      }
      train << row;
    }
  }
  std::ofstream summary(fs::path(dir) / "summary.json");
  summary
      << "{\"name\": \"fixture\", \"tracking_rms_mm\": 1.2, \"tracking_max_mm\": 3.0, "
         "\"completion_rate\": 1.0, \"torque_diff_nm\": 2.5, \"torque_diff_pairs_nm\": [1, 2, 3], "
         "\"cycles_to_converge\": "
      << (o.converged ? std::to_string(int(o.attempts * 0.7)) : std::string("null"))
      << ", \"train_cycles\": " << o.attempts << ", \"load_kg\": 3}\n";
}

// Number of eval rows WriteFixtureRun writes.
inline int FixtureEvalRows(const FixtureOptions& o) {
  return o.cycles * kPointsPerCycle * o.steps_per_point;
}

}  // namespace render_test
