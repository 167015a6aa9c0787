#include "app/live/view_server.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <httplib.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "app/live/http_guard.h"
#include "app/live/live_options.h"
#include "base/files.h"

namespace app::live {
namespace {

namespace fs = std::filesystem;
using internal::SetError;
using internal::SetJson;
using nlohmann::json;

constexpr const char* kAddress = "127.0.0.1";
constexpr int kServerThreads = 4;
// How deep below a RUNS_DIR run folders are looked for (runs/sweep/variant/seed=101/real), how
// many folder entries one look may visit, and how many runs it lists.
constexpr int kMaxDepth = 5;
constexpr std::size_t kMaxEntriesVisited = 200000;
constexpr std::size_t kMaxRuns = 2000;
// Bounds on what one request reads: a CSV file; summary.json or config.yaml; a file served as it
// is.
constexpr std::uint64_t kMaxCsvBytes = std::uint64_t{256} << 20;
constexpr std::uint64_t kMaxSmallFileBytes = std::uint64_t{4} << 20;
constexpr std::uint64_t kMaxServedFileBytes = std::uint64_t{64} << 20;
// The evaluation's path error is sent at most this many points (every k-th step).
constexpr std::size_t kMaxEvalPoints = 6000;
constexpr int kStartWaits = 5000;  // ms Serve waits for the listening thread to run
constexpr double kMmPerM = 1000.0;

struct ServedType {
  const char* extension;
  const char* content_type;
};
// The files of a run folder a page may fetch as they are (docs/run-folder.md): no checkpoints,
// no video, nothing else.
constexpr std::array<ServedType, 8> kServedTypes{{{".png", "image/png"},
                                                  {".svg", "image/svg+xml"},
                                                  {".pdf", "application/pdf"},
                                                  {".json", "application/json"},
                                                  {".yaml", "text/plain; charset=utf-8"},
                                                  {".csv", "text/plain; charset=utf-8"},
                                                  {".md", "text/plain; charset=utf-8"},
                                                  {".txt", "text/plain; charset=utf-8"}}};
// How long the server waits for a --live page it asks for records.
constexpr time_t kLiveTimeout_s = 2;
// What a --live page is asked for: its endpoints that the view page draws.
constexpr std::array<const char*, 3> kLiveEndpoints{"status", "attempts", "evals"};
// An SVG opened by itself is a document of this origin: none of its scripts may run.
constexpr const char* kSvgPolicy = "default-src 'none'; style-src 'unsafe-inline'";

// One of the folders given on the command line.
struct Root {
  std::string label;  // as given, for the page
  fs::path real;      // canonical: symlinks resolved
};

// A run folder found below a root; `id` ("ROOT_INDEX" or "ROOT_INDEX/path/below") names it in
// requests, and every file of it is asked for as ID/FILE.
struct Run {
  std::string id;
  std::string name;
};

// Whether `p` lies strictly below `root` (both canonical).
bool Inside(const fs::path& p, const fs::path& root) {
  const auto [r, q] = std::mismatch(root.begin(), root.end(), p.begin(), p.end());
  return r == root.end() && q != p.end();
}

std::vector<std::string> Split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::size_t at = 0;
  for (;;) {
    const std::size_t end = text.find(sep, at);
    parts.push_back(text.substr(at, end == std::string::npos ? std::string::npos : end - at));
    if (end == std::string::npos) return parts;
    at = end + 1;
  }
}

// A request that cannot be answered: the HTTP status and why.
struct Refusal {
  int status;
  std::string message;
};

// A CSV file of a run folder (docs/run-folder.md: no quoting): its header and rows; a row with
// another number of cells than the header (a file cut short) is left out.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  int Column(const std::string& name) const {
    const auto at = std::find(header.begin(), header.end(), name);
    return at == header.end() ? -1 : static_cast<int>(at - header.begin());
  }
};

Csv ParseCsv(const std::string& text) {
  Csv csv;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> cells = Split(line, ',');
    if (csv.header.empty()) {
      csv.header = std::move(cells);
    } else if (cells.size() == csv.header.size()) {
      csv.rows.push_back(std::move(cells));
    }
  }
  return csv;
}

// A cell as a number (NaN for `nan` or text).
double Number(const std::string& cell) {
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  return end != cell.c_str() && *end == '\0' ? v : std::nan("");
}

json NumberOrNull(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

// train.csv as columns: numbers (null for nan), text where a column holds text (fail_cause).
json Columns(const Csv& csv) {
  json columns = json::object();
  for (std::size_t c = 0; c < csv.header.size(); ++c) {
    json values = json::array();
    bool text = false;
    for (const auto& row : csv.rows) {
      const double v = Number(row[c]);
      text = text || (std::isnan(v) && row[c] != "nan");
    }
    for (const auto& row : csv.rows) {
      values.push_back(text ? json(row[c]) : NumberOrNull(Number(row[c])));
    }
    columns[csv.header[c]] = std::move(values);
  }
  return {{"rows", csv.rows.size()}, {"columns", std::move(columns)}};
}

// eval.csv's logged cycles (output.eval_log_cycles): per cycle the tracking error of
// docs/design.md §5 (the path error at every step: rms and max), its steps and whether it
// completed; and the path error along the evaluation.
json EvalCycles(const Csv& csv) {
  const int cycle = csv.Column("cycle"), t = csv.Column("t_s"), err = csv.Column("path_err_m");
  const int done = csv.Column("done"), cause = csv.Column("fail_cause");
  if (cycle < 0 || t < 0 || err < 0) {
    throw std::runtime_error("eval.csv has no cycle, t_s or path_err_m column");
  }
  struct Cycle {
    int steps = 0;
    double sum_sq_mm2 = 0.0, max_mm = 0.0;
    bool completed = false;
  };
  std::map<int, Cycle> cycles;
  json t_s = json::array(), err_mm = json::array();
  const std::size_t stride = csv.rows.size() / kMaxEvalPoints + 1;
  for (std::size_t i = 0; i < csv.rows.size(); ++i) {
    const auto& row = csv.rows[i];
    const double e_mm = Number(row[err]) * kMmPerM;
    Cycle& c = cycles[static_cast<int>(Number(row[cycle]))];
    ++c.steps;
    if (std::isfinite(e_mm)) {
      c.sum_sq_mm2 += e_mm * e_mm;
      c.max_mm = std::max(c.max_mm, e_mm);
    }
    if (done >= 0 && row[done] == "1") c.completed = cause < 0 || row[cause] == "none";
    if (i % stride == 0) {
      t_s.push_back(NumberOrNull(Number(row[t])));
      err_mm.push_back(NumberOrNull(e_mm));
    }
  }
  json per_cycle = json::array();
  for (const auto& [n, c] : cycles) {
    per_cycle.push_back({{"cycle", n},
                         {"steps", c.steps},
                         {"completed", c.completed},
                         {"tracking_rms_mm", std::sqrt(c.sum_sq_mm2 / c.steps)},
                         {"tracking_max_mm", c.max_mm}});
  }
  return {{"cycles", per_cycle}, {"t_s", t_s}, {"path_err_mm", err_mm}};
}

// config.yaml as dotted keys ("train.max_attempts") and their values as written.
void Flatten(const YAML::Node& node, const std::string& key, json& out) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string k = kv.first.as<std::string>();
      Flatten(kv.second, key.empty() ? k : key + "." + k, out);
    }
  } else if (node.IsScalar()) {
    out[key] = node.Scalar();
  } else if (node.IsSequence()) {
    YAML::Emitter e;
    e << YAML::Flow << node;
    out[key] = e.c_str();
  } else {
    out[key] = "null";
  }
}

}  // namespace

bool IsRunFolder(const fs::path& dir) {
  std::error_code ec;
  auto file = [&](const char* name) { return fs::is_regular_file(dir / name, ec); };
  return file("config.yaml") && (file("train.csv") || file("eval.csv") || file("summary.json"));
}

struct ViewServer::Impl {
  std::vector<Root> roots;
  std::vector<int> live_ports;
  httplib::Server http;
  std::thread thread;
  int port = 0;
  std::string url;
  int runs_found = 0;

  // The run folders below the roots now, in a stable order. Symlinked folders are not followed
  // (their files could lie anywhere); hidden folders and figures/ are not looked into.
  std::vector<Run> FindRuns() const {
    std::vector<Run> runs;
    for (std::size_t i = 0; i < roots.size(); ++i) {
      const Root& root = roots[i];
      const std::string index = std::to_string(i);
      std::vector<Run> below;
      if (IsRunFolder(root.real)) runs.push_back({index, root.label});
      std::error_code ec;
      fs::recursive_directory_iterator it(root.real, fs::directory_options::skip_permission_denied,
                                          ec);
      std::size_t visited = 0;
      for (; !ec && it != fs::recursive_directory_iterator() && visited < kMaxEntriesVisited &&
             runs.size() + below.size() < kMaxRuns;
           it.increment(ec), ++visited) {
        const fs::directory_entry& entry = *it;
        const std::string leaf = entry.path().filename().string();
        std::error_code type_ec;
        if (entry.is_symlink(type_ec) || !entry.is_directory(type_ec)) continue;
        if (leaf.starts_with(".") || leaf == "figures") {
          it.disable_recursion_pending();
          continue;
        }
        if (it.depth() + 1 >= kMaxDepth) it.disable_recursion_pending();
        if (IsRunFolder(entry.path())) {
          const std::string rel = entry.path().lexically_relative(root.real).generic_string();
          below.push_back({index + "/" + rel, root.label + "/" + rel});
        }
      }
      std::sort(below.begin(), below.end(), [](const Run& a, const Run& b) { return a.id < b.id; });
      runs.insert(runs.end(), below.begin(), below.end());
    }
    return runs;
  }

  // The file that `rel` ("ROOT_INDEX/path/in/it") names, canonical, if it lies inside that root:
  // no empty, "." or ".." part, and no symlink that leads out.
  fs::path Resolve(const std::string& rel, Refusal* refusal) const {
    const std::vector<std::string> parts = Split(rel, '/');
    const std::string& index = parts.front();
    const bool digits =
        !index.empty() && index.size() < 4 &&
        std::all_of(index.begin(), index.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (parts.size() < 2 || !digits || std::stoul(index) >= roots.size()) {
      *refusal = {403, "refused: '" + rel +
                           "' names no folder gaitlab view was given (expected "
                           "ROOT/PATH, ROOT one of 0-" +
                           std::to_string(roots.size() - 1) + ")"};
      return {};
    }
    const Root& root = roots[std::stoul(index)];
    fs::path candidate = root.real;
    for (std::size_t i = 1; i < parts.size(); ++i) {
      if (parts[i].empty() || parts[i] == "." || parts[i] == ".." ||
          parts[i].find('\0') != std::string::npos) {
        *refusal = {403, "refused: '" + rel + "': a path with '..', '.' or '//' in it"};
        return {};
      }
      candidate /= parts[i];
    }
    std::error_code ec;
    const fs::path real = fs::canonical(candidate, ec);
    if (ec) {
      *refusal = {404, "not found: " + rel};
      return {};
    }
    if (!Inside(real, root.real)) {
      *refusal = {403, "refused: '" + rel + "' leads outside " + root.label + " (a symlink)"};
      return {};
    }
    return real;
  }

  // A file inside the roots, read whole (at most `max_bytes`). nullopt with `refusal` set when
  // it is outside, missing or too large.
  std::optional<std::string> Read(const std::string& rel, std::uint64_t max_bytes,
                                  Refusal* refusal) const {
    const fs::path path = Resolve(rel, refusal);
    if (path.empty()) return std::nullopt;
    try {
      return base::ReadFileBounded(path, max_bytes, "run file");
    } catch (const base::FileError& e) {
      const bool large = e.reason().find("more than the limit") != std::string::npos;
      *refusal = {large ? 413 : 404, rel + ": " + e.reason()};
      return std::nullopt;
    }
  }

  // GET /api/ENDPOINT of the --live page at `port` (one given on the command line), or nullopt
  // with `refusal` set.
  std::optional<json> AskLive(int port, const std::string& endpoint, Refusal* refusal) const {
    if (std::find(live_ports.begin(), live_ports.end(), port) == live_ports.end() ||
        std::find(kLiveEndpoints.begin(), kLiveEndpoints.end(), endpoint) == kLiveEndpoints.end()) {
      *refusal = {403,
                  "refused: gaitlab view asks only the --live ports it was given, for "
                  "status, attempts or evals"};
      return std::nullopt;
    }
    httplib::Client client(kAddress, port);
    client.set_connection_timeout(kLiveTimeout_s);
    client.set_read_timeout(kLiveTimeout_s);
    const httplib::Result r = client.Get(("/api/" + endpoint).c_str());
    json j = r && r->status == 200 ? json::parse(r->body, nullptr, false) : json();
    if (!r || r->status != 200 || j.is_discarded()) {
      *refusal = {502, "the live page on port " + std::to_string(port) + " does not answer"};
      return std::nullopt;
    }
    return j;
  }

  // A --live page as a run: its name and state from its status, its records asked for by the page.
  json LiveRunJson(int port) const {
    Refusal refusal;
    const std::optional<json> status = AskLive(port, "status", &refusal);
    const std::string where = "live :" + std::to_string(port);
    return {{"id", "live/" + std::to_string(port)},
            {"name", status ? status->value("name", "?") + " (" + where + ")" : where},
            {"live", port},
            {"answering", status.has_value()},
            {"state", status ? status->value("state", "") : "not answering"},
            {"finished", false},
            {"summary", nullptr},
            {"config", json::object()},
            {"figures", json::array()},
            {"train", false},
            {"eval", false}};
  }

  json RunJson(const Run& run) const {
    json j = {{"id", run.id}, {"name", run.name}};
    Refusal refusal;
    j["summary"] = nullptr;
    if (const auto text = Read(run.id + "/summary.json", kMaxSmallFileBytes, &refusal)) {
      j["summary"] = json::parse(*text, nullptr, false);
      if (j["summary"].is_discarded()) j["summary"] = nullptr;
    }
    j["finished"] = !j["summary"].is_null();
    j["config"] = json::object();
    if (const auto text = Read(run.id + "/config.yaml", kMaxSmallFileBytes, &refusal)) {
      try {
        Flatten(YAML::Load(*text), "", j["config"]);
      } catch (const YAML::Exception& e) {
        j["config_error"] = std::string("config.yaml: ") + e.what();
      }
    }
    j["figures"] = json::array();
    const fs::path figures = Resolve(run.id + "/figures", &refusal);
    std::error_code ec;
    if (!figures.empty() && fs::is_directory(figures, ec)) {
      std::vector<std::string> names;
      for (const auto& entry : fs::directory_iterator(figures, ec)) {
        const std::string name = entry.path().filename().string();
        const std::string ext = entry.path().extension().string();
        // Listed only where /files serves it: a symlink out is left out.
        if ((ext == ".png" || ext == ".svg") &&
            !Resolve(run.id + "/figures/" + name, &refusal).empty() && entry.is_regular_file(ec)) {
          names.push_back(name);
        }
      }
      std::sort(names.begin(), names.end());
      j["figures"] = names;
    }
    j["train"] = !Resolve(run.id + "/train.csv", &refusal).empty();
    j["eval"] = !Resolve(run.id + "/eval.csv", &refusal).empty();
    return j;
  }

  // GET PATH?run=ID: `answer` of the run's CSV file FILE.
  template <class Answer>
  void ServeCsv(const char* path, const char* file, Answer answer) {
    http.Get(path, [this, file, answer](const httplib::Request& req, httplib::Response& res) {
      Refusal refusal;
      const auto text = Read(req.get_param_value("run") + "/" + file, kMaxCsvBytes, &refusal);
      if (!text) {
        SetError(res, refusal.status, refusal.message);
        return;
      }
      try {
        SetJson(res, answer(ParseCsv(*text)));
      } catch (const std::exception& e) {
        SetError(res, 422, std::string(file) + ": " + e.what());
      }
    });
  }

  void Routes() {
    http.Get("/", [](const httplib::Request&, httplib::Response& res) {
      internal::SetBody(res, kViewPage, "text/html; charset=utf-8");
    });
    http.Get("/api/runs", [this](const httplib::Request&, httplib::Response& res) {
      json roots_json = json::array(), runs = json::array();
      for (const Root& r : roots) roots_json.push_back(r.label);
      for (const Run& run : FindRuns()) runs.push_back(RunJson(run));
      for (const int port : live_ports) runs.push_back(LiveRunJson(port));
      SetJson(res, {{"roots", roots_json}, {"runs", runs}});
    });
    http.Get("/api/live", [this](const httplib::Request& req, httplib::Response& res) {
      Refusal refusal;
      std::optional<json> j;
      try {
        j = AskLive(std::stoi(req.get_param_value("port")), req.get_param_value("what"), &refusal);
      } catch (const std::exception&) {
        refusal = {400, "expected /api/live?port=PORT&what=status|attempts|evals"};
      }
      if (j) {
        SetJson(res, *j);
      } else {
        SetError(res, refusal.status, refusal.message);
      }
    });
    ServeCsv("/api/train", "train.csv", Columns);
    ServeCsv("/api/eval", "eval.csv", EvalCycles);
    http.Get(R"(/files/(.+))", [this](const httplib::Request& req, httplib::Response& res) {
      const std::string rel = req.matches[1];
      const std::string ext = fs::path(rel).extension().string();
      const auto type = std::find_if(kServedTypes.begin(), kServedTypes.end(),
                                     [&](const ServedType& t) { return ext == t.extension; });
      if (type == kServedTypes.end()) {
        SetError(res, 403, "refused: gaitlab view serves figures and text files of runs only");
        return;
      }
      Refusal refusal;
      const auto bytes = Read(rel, kMaxServedFileBytes, &refusal);
      if (!bytes) {
        SetError(res, refusal.status, refusal.message);
        return;
      }
      if (ext == ".svg") res.set_header("Content-Security-Policy", kSvgPolicy);
      internal::SetBody(res, std::move(*bytes), type->content_type);
    });
  }
};

ViewServer::ViewServer(const ViewOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  if (options.runs_dirs.empty()) {
    throw std::invalid_argument("gaitlab view: give at least one RUNS_DIR");
  }
  for (const fs::path& dir : options.runs_dirs) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) {
      throw std::invalid_argument("gaitlab view: " + dir.string() +
                                  (fs::exists(dir, ec) ? " is not a folder" : " does not exist"));
    }
    m.roots.push_back({dir.string(), fs::canonical(dir)});
  }
  const std::vector<Run> runs = m.FindRuns();
  for (std::size_t i = 0; i < m.roots.size(); ++i) {
    const std::string prefix = std::to_string(i);
    const bool any = std::any_of(runs.begin(), runs.end(), [&](const Run& r) {
      return r.id == prefix || r.id.starts_with(prefix + "/");
    });
    if (!any) {
      throw std::invalid_argument(
          "gaitlab view: " + m.roots[i].label +
          " holds no run folder (a folder with config.yaml beside train.csv, eval.csv or "
          "summary.json, at most " +
          std::to_string(kMaxDepth) + " levels down)");
    }
  }
  m.runs_found = static_cast<int>(runs.size());
  for (const int p : options.live_ports) {
    if (p <= 0 || p > 65535) {
      throw std::invalid_argument("--live-port: expected a port number 1-65535, got " +
                                  std::to_string(p));
    }
  }
  m.live_ports = options.live_ports;
  const std::optional<int> port = internal::ParsePort(options.port, "--port");
  internal::ConfigureServer(m.http, kServerThreads);
  m.port = internal::BindPort(m.http, kAddress, port, kDefaultViewPort, kViewPortsTried, "--port");
  m.url = std::string("http://") + kAddress + ":" + std::to_string(m.port) + "/";
  internal::GuardHost(m.http, ServedHosts(kAddress, m.port), m.url);
  m.Routes();
}

ViewServer::~ViewServer() {
  Stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

void ViewServer::Serve() {
  Impl& m = *impl_;
  m.thread = std::thread([&m] { m.http.listen_after_bind(); });
  // Until it runs, stop() cannot end it.
  for (int i = 0; i < kStartWaits && !m.http.is_running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

void ViewServer::Stop() {
  impl_->http.stop();
}

const std::string& ViewServer::url() const {
  return impl_->url;
}
int ViewServer::port() const {
  return impl_->port;
}
int ViewServer::runs_found() const {
  return impl_->runs_found;
}

}  // namespace app::live
