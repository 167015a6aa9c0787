#pragma once
/// `gaitlab view RUNS_DIR...`: the live page's charts over run folders that are finished or being
/// written (docs/design.md §13). It reads only what the folders hold (docs/run-folder.md), each
/// time the page asks, so a run still training shows its latest checkpoint's rows. It serves on
/// 127.0.0.1 only, and no file outside the folders it was given: paths are resolved (symlinks
/// too) and must stay inside; reads are bounded. The page and its endpoints are documented in
/// README.md ("Browsing finished runs").

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace app::live {

struct ViewOptions {
  /// The folders to browse: each a run folder, or a folder with run folders below it (a sweep,
  /// `runs/`).
  std::vector<std::filesystem::path> runs_dirs;
  /// --port: "" for the default (kDefaultViewPort or the next free one), 0 for any free port.
  std::string port;
  /// --live-port: ports of `--live` pages on 127.0.0.1 whose runs appear beside the folders' (the
  /// server asks them for their records; only these ports, only loopback).
  std::vector<int> live_ports;
};

/// `gaitlab view` without --port listens here, or on the next free port of the following
/// kViewPortsTried − 1 (below the live pages' 8484).
inline constexpr int kDefaultViewPort = 8464;
inline constexpr int kViewPortsTried = 16;

/// A run folder: config.yaml beside train.csv, eval.csv or summary.json.
bool IsRunFolder(const std::filesystem::path& dir);

class ViewServer {
 public:
  /// Finds the runs and binds 127.0.0.1 (nothing is served before Serve).
  /// @throws std::invalid_argument (exit code 2) for a RUNS_DIR that does not exist, is not a
  /// folder or holds no run folder, or for a bad port; std::runtime_error when no port can be
  /// bound.
  explicit ViewServer(const ViewOptions& options);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  /// Serves on the server's threads until Stop or the destructor.
  void Serve();
  void Stop();
  /// http://127.0.0.1:PORT/
  const std::string& url() const;
  int port() const;
  /// The run folders found when it started (the page finds them again each time it asks).
  int runs_found() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// The page (app/live/view_page.html with app/live/charts.js, compiled in).
extern const char* const kViewPage;

}  // namespace app::live
