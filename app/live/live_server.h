#pragma once
/// `--live`: a page that gaitlab serves itself while it trains, evaluates or drives a limb
/// (docs/design.md §13). The server runs on threads of its own; the training loop and the control
/// loop only hand it plain records (Publish…), which never wait for the server: they go to an
/// outbox owned by the publishing thread, moved over under a mutex the server holds only to copy,
/// and taken with try_lock (what does not go over now goes at the next publish). The page and the
/// JSON and event-stream endpoints are documented in README.md ("Watching a run live").
///
/// One thread publishes (the command's main thread); any number of HTTP threads read.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/live/live_options.h"
#include "render/run_records.h"
#include "sim2d/tracking_env.h"

namespace app::live {

/// What the page shows: training curves, evaluation cycles, or a limb's signals.
enum class LiveMode { kTrain, kEval, kReal, kEmulate };
inline constexpr int kNumLiveModes = static_cast<int>(LiveMode::kEmulate) + 1;
const char* ToString(LiveMode mode);

/// One training attempt (a train.csv row's numbers).
struct LiveAttempt {
  int attempt = 0;
  int steps = 0;
  long long total_steps = 0;
  int points_reached = 0;
  bool completed = false;
  double ret = 0.0;
  double epsilon = 0.0;
  double loss = render::kNaN;  ///< NaN when no learning step ran
  double wall_s = 0.0;
};

/// One greedy evaluation during training.
struct LiveEval {
  int attempt = 0;  ///< the attempts trained before it
  double completion_rate = 0.0;
  double tracking_rms_mm = 0.0;
  double tracking_max_mm = 0.0;
};

/// One evaluation cycle (gaitlab eval, the final evaluation of a run, a real run).
struct LiveCycle {
  int cycle = 0;  ///< 1-based
  bool completed = false;
  int steps = 0;
  double tracking_rms_mm = 0.0;
  double tracking_max_mm = 0.0;
};

/// What the safety layer did on a control step.
enum class LiveSafety {
  kRunning,       ///< nothing to report
  kFeedbackLate,  ///< a motor's reply missed this step (the limb stops after real.stale_periods)
  kSoftLimit,     ///< a command into a soft limit was cut back
};
inline constexpr int kNumLiveSafeties = static_cast<int>(LiveSafety::kSoftLimit) + 1;
const char* ToString(LiveSafety safety);

/// One control step of a limb, joint side (real) or one round of commands (emulate).
struct LiveSample {
  double t_s = 0.0;  ///< since the run began, s
  std::array<double, 3> omega_cmd_rad_s{};
  std::array<double, 3> omega_rad_s{};
  std::array<double, 3> q_cmd_rad{};  ///< the MIT command's position reference
  std::array<double, 3> q_rad{};
  std::array<double, 3> tau_nm{};
  double jitter_ms = render::kNaN;   ///< real: the step's lateness; emulate: interval − period
  double latency_ms = render::kNaN;  ///< command to reply, the slowest motor of the step
  LiveSafety safety = LiveSafety::kRunning;
  std::uint8_t joints = 0;      ///< bit j: joint j is the one the safety state is about
  std::uint8_t motor_mode = 0;  ///< emulate: bit j set while motor j is in motor mode
};

class LiveServer {
 public:
  /// Binds the port (nothing is served before Serve). `name` is the run's name for the page.
  /// @throws std::invalid_argument for a bad port or address (exit code 2, as a bad flag);
  /// std::runtime_error when no port can be bound.
  LiveServer(const LiveOptions& options, LiveMode mode, std::string name);
  /// Ends the event streams (an `end` event) and stops serving.
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  /// Starts serving on the server's threads and logs the URL.
  void Serve(const std::string& status);
  /// http://ADDRESS:PORT/
  const std::string& url() const;
  int port() const;

  /// The STOP button raises hw::StopRequested(), the flag SIGINT raises.
  void EnableStop();
  /// The STEP button sets `release` (what Enter sets under --step); it must outlive the server.
  void EnableStep(std::atomic<bool>* release);

  // Publishing, from the one publishing thread; none of these waits for the server.
  void PublishAttempt(const LiveAttempt& attempt);
  void PublishEval(const LiveEval& eval);
  void PublishCycle(const LiveCycle& cycle);
  void PublishSample(const LiveSample& sample);
  /// The run's state in a word ("training", "homing", "stopped") and a line of detail.
  void PublishStatus(const std::string& state, const std::string& detail = "");
  /// Whether a page asked for frames lately: when not, PublishFrame costs nothing, and callers
  /// may skip building the step.
  bool frames_wanted() const;
  /// The frame's step: the limb drawn as the rollout video draws it. `new_trail` starts the
  /// endpoint's path anew (a new attempt or cycle); `plan` replaces the gait points drawn.
  void PublishFrame(const render::EvalStep& step, bool new_trail,
                    const std::vector<render::GaitPoint>* plan = nullptr);
  /// The env's step `r` as a frame (cycle number `label` in the frame's stamp), when wanted.
  void PublishEnvFrame(const sim2d::TrackingEnv& env, const sim2d::StepResult& r, int label);
  /// Moves whatever the outbox still holds, waiting for the lock (the end of a run).
  void Flush();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// Starts a server when `options` ask for one, else returns null. @throws std::invalid_argument
/// for --live-bind without --live, or as LiveServer.
std::unique_ptr<LiveServer> MaybeLiveServer(const LiveOptions& options, LiveMode mode,
                                            const std::string& name);

/// The page (app/live/live_page.html, compiled in), with its placeholders.
extern const char* const kLivePage;

}  // namespace app::live
