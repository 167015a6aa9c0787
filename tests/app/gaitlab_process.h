#pragma once
// Runs the real gaitlab binary for the end-to-end tests.

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

namespace gaitlab_test {

struct Result {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh, empty temporary folder for one test.
inline std::filesystem::path TempDir(const std::string& name) {
  std::random_device rd;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("gaitlab_test_" + name + "_" + std::to_string(rd()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// Runs `gaitlab ARGS` (ARGS already shell-quoted) in `cwd`.
inline Result Gaitlab(const std::string& args,
                      const std::filesystem::path& cwd = GAITLAB_SOURCE_DIR) {
  const auto tmp = TempDir("proc");
  const std::string cmd = "cd '" + cwd.string() + "' && '" GAITLAB_BIN "' " + args + " >'" +
                          (tmp / "out").string() + "' 2>'" + (tmp / "err").string() +
                          "' </dev/null";
  const int status = std::system(cmd.c_str());
  Result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = Slurp(tmp / "out");
  r.err = Slurp(tmp / "err");
  std::filesystem::remove_all(tmp);
  return r;
}

/// A CSV file of a run folder (docs/run-folder.md: no quoting) as its header and rows.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  const std::string& Cell(std::size_t row, const std::string& column) const {
    const auto at = std::find(header.begin(), header.end(), column);
    return rows.at(row).at(static_cast<std::size_t>(at - header.begin()));
  }
  double Number(std::size_t row, const std::string& column) const {
    return std::stod(Cell(row, column));
  }
};

inline Csv ReadCsv(const std::filesystem::path& path) {
  std::istringstream in(Slurp(path));
  Csv csv;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    if (csv.header.empty()) {
      csv.header = cells;
    } else {
      csv.rows.push_back(cells);
    }
  }
  return csv;
}

/// A run's train.csv without its wall_s column, the one number the wall clock decides.
inline std::string TrainRowsWithoutWall(const std::filesystem::path& run) {
  Csv csv = ReadCsv(run / "train.csv");
  const auto wall = std::find(csv.header.begin(), csv.header.end(), "wall_s") - csv.header.begin();
  csv.rows.insert(csv.rows.begin(), csv.header);
  std::string out;
  for (std::vector<std::string>& cells : csv.rows) {
    cells.erase(cells.begin() + wall);
    for (const auto& cell : cells) out += cell + ",";
    out += "\n";
  }
  return out;
}

/// Writes `text` to `path`.
inline void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

/// A tiny training budget: seconds, not minutes.
inline constexpr const char* kTinyExperiment = R"(name: tiny
load: {mass_kg: 3}
train: {max_attempts: 12, eval_every_attempts: 6, eval_cycles: 1, checkpoint_every_attempts: 6}
dqn: {learning_starts: 200, epsilon_decay_steps: 2000, replay_capacity: 5000}
eval: {cycles: 2}
output: {figures: false}
)";

}  // namespace gaitlab_test
