#include "app/live/live_server.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>

#include <arpa/inet.h>
#include <httplib.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include "app/live/connection_limits.h"
#include "app/live/http_guard.h"
#include "hw/stop_signal.h"
#include "render/video.h"

namespace app::live {
namespace {

using Clock = std::chrono::steady_clock;
using internal::SetError;
using internal::SetJson;
using nlohmann::json;

// Frames go over at most this often (the page asks for about as many).
constexpr auto kFramePeriod = std::chrono::milliseconds(100);
// A page that asked for a frame within this long still wants them.
constexpr auto kFramesWantedFor = std::chrono::seconds(3);
// An idle event stream sends a comment this often (it finds a closed page so).
constexpr auto kStreamKeepAlive = std::chrono::seconds(1);
// Events that come faster are gathered into one write.
constexpr auto kStreamBatch = std::chrono::milliseconds(50);
// Bounds on what the server keeps: past kMaxAttempts every other stored attempt is dropped (the
// curves keep their span); samples are the last minute at 100 Hz; a trail is 30 s at 100 Hz.
constexpr std::size_t kMaxAttempts = std::size_t{1} << 17;
constexpr std::size_t kMaxEvals = std::size_t{1} << 14;
constexpr std::size_t kMaxCycles = std::size_t{1} << 16;
constexpr std::size_t kMaxSamples = 6000;
constexpr std::size_t kMaxTrail = 3000;
// Event streams at once, and the HTTP threads (streams, frames and the JSON endpoints).
constexpr int kMaxStreams = 4;
constexpr int kServerThreads = 8;
// What one connection may cost (connection_limits.h): the page's requests are a few hundred bytes
// of headers and no body, and arrive at once over loopback. One request per connection, so every
// request is read under the limits; a thread waits at most about kRequestTimeout for a client.
constexpr std::size_t kMaxRequestBytes = 16 * 1024;
constexpr std::size_t kMaxBodyBytes = 0;  // the buttons send none
constexpr auto kRequestTimeout = std::chrono::seconds(1);
constexpr time_t kKeepAliveTimeout_s = 1;
// The frame: the rollout video's drawing at a size a browser shows beside the charts.
constexpr int kFrameWidthPx = 800;
constexpr int kFrameHeightPx = 450;
constexpr int kFrameQuality = 80;
constexpr int kTokenBytes = 16;
constexpr const char* kTokenHeader = "X-Gaitlab-Token";
constexpr const char* kTokenPlaceholder = "{{TOKEN}}";
constexpr const char* kHistoryPlaceholder = "{{HISTORY}}";
// The server threads' nice value (the loops run at the process's, 0 by default).
constexpr int kServerNice = 10;
// How many milliseconds Serve waits for the listening thread to run.
constexpr int kStartWaits = 5000;

json Number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}
json Triple(const std::array<double, 3>& v) {
  return json::array({Number(v[0]), Number(v[1]), Number(v[2])});
}
json JointList(std::uint8_t bits) {
  json j = json::array();
  for (int i = 0; i < 3; ++i) {
    if (bits & (1 << i)) j.push_back(i + 1);
  }
  return j;
}

json ToJson(const LiveAttempt& a) {
  return {{"attempt", a.attempt},         {"steps", a.steps},
          {"total_steps", a.total_steps}, {"points_reached", a.points_reached},
          {"completed", a.completed},     {"return", Number(a.ret)},
          {"epsilon", Number(a.epsilon)}, {"loss", Number(a.loss)},
          {"wall_s", Number(a.wall_s)}};
}
json ToJson(const LiveEval& e) {
  return {{"attempt", e.attempt},
          {"completion_rate", Number(e.completion_rate)},
          {"tracking_rms_mm", Number(e.tracking_rms_mm)},
          {"tracking_max_mm", Number(e.tracking_max_mm)}};
}
json ToJson(const LiveCycle& c) {
  return {{"cycle", c.cycle},
          {"completed", c.completed},
          {"steps", c.steps},
          {"tracking_rms_mm", Number(c.tracking_rms_mm)},
          {"tracking_max_mm", Number(c.tracking_max_mm)}};
}
using NumberedSample = std::pair<std::uint64_t, LiveSample>;  // with its sequence number

json ToJson(const NumberedSample& numbered) {
  const auto& [seq, s] = numbered;
  json motor_mode = json::array();
  for (int i = 0; i < 3; ++i) motor_mode.push_back((s.motor_mode & (1 << i)) != 0);
  return {{"seq", seq},
          {"t_s", Number(s.t_s)},
          {"omega_cmd_rad_s", Triple(s.omega_cmd_rad_s)},
          {"omega_rad_s", Triple(s.omega_rad_s)},
          {"q_cmd_rad", Triple(s.q_cmd_rad)},
          {"q_rad", Triple(s.q_rad)},
          {"tau_nm", Triple(s.tau_nm)},
          {"jitter_ms", Number(s.jitter_ms)},
          {"latency_ms", Number(s.latency_ms)},
          {"safety", ToString(s.safety)},
          {"joints", JointList(s.joints)},
          {"motor_mode", motor_mode}};
}

std::string Event(const char* name, const json& data) {
  return std::string("event: ") + name + "\ndata: " + data.dump() + "\n\n";
}

std::string RandomToken() {
  // Not the experiment's generator: the token must not be predictable, and it draws nothing the
  // run's results depend on.
  std::random_device device;
  std::string token;
  for (int i = 0; i < kTokenBytes; ++i) {
    char hex[3];
    std::snprintf(hex, sizeof hex, "%02x", static_cast<unsigned>(device() & 0xFF));
    token += hex;
  }
  return token;
}

bool SameToken(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;  // no early exit: the time taken says nothing of the token
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

std::string HostList(const std::vector<std::string>& hosts) {
  std::string list;
  for (const std::string& h : hosts) list += (list.empty() ? "" : ", ") + h;
  return list;
}

// A record's number in its list, rising: the attempt, the cycle, the sample's sequence number.
long long NumberOf(const LiveAttempt& a) {
  return a.attempt;
}
long long NumberOf(const LiveCycle& c) {
  return c.cycle;
}
long long NumberOf(const NumberedSample& s) {
  return static_cast<long long>(s.first);
}

// The records of `list` numbered above `n`.
template <class List>
std::vector<typename List::value_type> After(const List& list, long long n) {
  std::vector<typename List::value_type> after;
  for (const auto& record : list) {
    if (NumberOf(record) > n) after.push_back(record);
  }
  return after;
}

template <class Records>
json ToJsonArray(const Records& records) {
  json j = json::array();
  for (const auto& record : records) j.push_back(ToJson(record));
  return j;
}

// The largest number a cursor parameter may give: more digits than any count of records this
// server keeps, fewer than overflow a long long.
constexpr std::size_t kMaxSinceDigits = 15;

// A cursor parameter of a request, `since` by default: absent, 0 (everything); a whole number of
// at most kMaxSinceDigits decimal digits, that number; anything else (a sign, hex, NaN, text, a
// huge number), nullopt, answered with 400 rather than read as 0.
std::optional<long long> SinceOf(const httplib::Request& req, const char* name = "since") {
  if (!req.has_param(name)) return 0;
  const std::string text = req.get_param_value(name);
  const bool digits =
      !text.empty() && text.size() <= kMaxSinceDigits &&
      std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (!digits) return std::nullopt;
  return std::stoll(text);
}

void SetBadSince(httplib::Response& res, const httplib::Request& req, const char* name = "since") {
  std::string got = req.get_param_value(name);
  if (got.size() > 40) got = got.substr(0, 40) + "...";
  SetError(res, 400,
           std::string(name) + ": expected a whole number of records (0 to " +
               std::string(kMaxSinceDigits, '9') + "), got '" + got + "'");
}

}  // namespace

const char* ToString(LiveMode mode) {
  static constexpr std::array<const char*, kNumLiveModes> kNames{"train", "eval", "real",
                                                                 "emulate"};
  return kNames[static_cast<std::size_t>(mode)];
}

const char* ToString(LiveSafety safety) {
  static constexpr std::array<const char*, kNumLiveSafeties> kNames{"running", "feedback late",
                                                                    "soft limit"};
  return kNames[static_cast<std::size_t>(safety)];
}

struct LiveServer::Impl {
  // What the server shows, under `mutex`; the server holds it only to copy.
  struct Shared {
    std::string state, detail;
    std::uint64_t status_version = 1;
    std::vector<LiveAttempt> attempts;  // attempt numbers rise
    std::vector<LiveEval> evals;
    std::vector<LiveCycle> cycles;
    std::deque<NumberedSample> samples;
    std::uint64_t sample_seq = 0;
    std::vector<render::EvalStep> trail;
    std::vector<render::GaitPoint> plan;
    std::uint64_t frame_version = 0;
    std::uint64_t version = 1;  // any change
    bool closing = false;
  };
  // The publishing thread's side: filled without a lock, moved over when the lock is free.
  struct Outbox {
    std::vector<LiveAttempt> attempts;
    std::vector<LiveEval> evals;
    std::vector<LiveCycle> cycles;
    std::vector<LiveSample> samples;
    std::optional<std::pair<std::string, std::string>> status;
    std::vector<render::EvalStep> trail;
    std::vector<render::GaitPoint> plan;
    bool plan_changed = false;
    int plan_label = -1;
    bool frame_due = false;
    Clock::time_point last_frame{};
    bool dirty = false;
  };
  // Where one event stream is.
  struct Cursor {
    bool hello = false;
    std::uint64_t version = 0;
    std::uint64_t status_version = 0;
    long long attempt = 0;
    std::size_t evals = 0;
    long long cycle = 0;
    std::uint64_t sample_seq = 0;
    Clock::time_point last_write{};
  };

  LiveMode mode;
  std::string name;
  std::string address;
  int port = 0;
  std::string url;
  bool loopback = true;
  std::vector<std::string> hosts;  // the Host values served, lower case
  std::string token = RandomToken();
  std::atomic<bool> stop_enabled{false};
  std::atomic<std::atomic<bool>*> step_release{nullptr};
  std::atomic<int> streams{0};
  std::atomic<Clock::rep> frames_wanted_until{0};

  httplib::Server http;
  std::thread thread;

  std::mutex mutex;
  std::condition_variable changed;
  Shared shared;

  Outbox out;  // the publishing thread's only

  std::mutex render_mutex;  // one frame drawn at a time; guards the members below
  std::uint64_t rendered_version = 0;
  std::optional<render::RolloutView> view;
  std::string jpeg;

  // Moves the outbox over: with `wait`, for the lock; else only if it is free at once.
  void Move(bool wait) {
    if (!out.dirty) return;
    std::unique_lock<std::mutex> lock(mutex, std::defer_lock);
    if (wait) {
      lock.lock();
    } else if (!lock.try_lock()) {
      return;
    }
    Shared& s = shared;
    for (const LiveAttempt& a : out.attempts) {
      if (s.attempts.size() >= kMaxAttempts) {
        // Keep every other one: the curve keeps its span at half the resolution.
        std::size_t kept = 0;
        for (std::size_t i = 0; i < s.attempts.size(); i += 2) s.attempts[kept++] = s.attempts[i];
        s.attempts.resize(kept);
      }
      s.attempts.push_back(a);
    }
    for (const LiveEval& e : out.evals) {
      if (s.evals.size() < kMaxEvals) s.evals.push_back(e);
    }
    for (const LiveCycle& c : out.cycles) {
      if (s.cycles.size() < kMaxCycles) s.cycles.push_back(c);
    }
    for (const LiveSample& sample : out.samples) {
      s.samples.emplace_back(++s.sample_seq, sample);
      if (s.samples.size() > kMaxSamples) s.samples.pop_front();
    }
    if (out.status) {
      s.state = out.status->first;
      s.detail = out.status->second;
      ++s.status_version;
    }
    // The gait points go with the trail they belong to.
    if (out.frame_due) {
      s.trail = out.trail;
      if (out.plan_changed) s.plan = out.plan;
      out.plan_changed = false;
      ++s.frame_version;
    }
    ++s.version;
    lock.unlock();
    changed.notify_all();
    out.attempts.clear();
    out.evals.clear();
    out.cycles.clear();
    out.samples.clear();
    out.status.reset();
    out.frame_due = false;
    out.dirty = false;
  }

  void BumpStatus() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      ++shared.status_version;
      ++shared.version;
    }
    changed.notify_all();
  }

  bool TokenOk(const httplib::Request& req) const {
    return SameToken(req.get_header_value(kTokenHeader), token);
  }

  json Status() {
    std::lock_guard<std::mutex> lock(mutex);
    return {{"mode", ToString(mode)},
            {"name", name},
            {"gaitlab_version", GAITLAB_VERSION},
            {"state", shared.state},
            {"detail", shared.detail},
            {"stop", stop_enabled.load()},
            {"step", step_release.load() != nullptr},
            {"attempts", shared.attempts.empty() ? 0 : shared.attempts.back().attempt},
            {"evals", shared.evals.size()},
            {"cycles", shared.cycles.size()},
            {"samples", shared.sample_seq},
            {"frames", shared.frame_version}};
  }

  // The data of the event stream's `hello` and `status` events.
  json HelloEvent() const { return {{"mode", ToString(mode)}, {"name", name}}; }
  json StatusEvent(const Shared& s) const {
    return {{"state", s.state},
            {"detail", s.detail},
            {"stop", stop_enabled.load()},
            {"step", step_release.load() != nullptr}};
  }

  // What the page shows at once, before its event stream brings anything: the stream's hello
  // and status, every record so far, and where the stream is to go on from.
  json History() {
    std::lock_guard<std::mutex> lock(mutex);
    const Shared& s = shared;
    return {{"hello", HelloEvent()},
            {"status", StatusEvent(s)},
            {"attempts", ToJsonArray(s.attempts)},
            {"evals", ToJsonArray(s.evals)},
            {"cycles", ToJsonArray(s.cycles)},
            {"samples", ToJsonArray(s.samples)},
            {"cursor",
             {{"attempt", s.attempts.empty() ? 0 : s.attempts.back().attempt},
              {"evals", s.evals.size()},
              {"cycle", s.cycles.empty() ? 0 : s.cycles.back().cycle},
              {"sample", s.samples.empty() ? 0 : s.samples.back().first}}}};
  }

  void ServeFrame(httplib::Response& res) {
    frames_wanted_until.store((Clock::now() + kFramesWantedFor).time_since_epoch().count(),
                              std::memory_order_relaxed);
    std::lock_guard<std::mutex> render_lock(render_mutex);
    std::vector<render::EvalStep> trail;
    std::vector<render::GaitPoint> plan;
    std::uint64_t version = 0;
    {
      std::lock_guard<std::mutex> lock(mutex);
      version = shared.frame_version;
      if (version != rendered_version) {
        trail = shared.trail;
        plan = shared.plan;
      }
    }
    if (version != rendered_version && !trail.empty()) {
      try {
        const render::RolloutView v = render::ComputeRolloutView(trail, plan);
        view = view ? render::RolloutView::Union(*view, v) : v;
        const std::vector<std::uint8_t> bytes = render::EncodeRolloutFrameJpeg(
            trail, plan, trail.size() - 1, 0, *view, kFrameWidthPx, kFrameHeightPx, kFrameQuality);
        jpeg.assign(bytes.begin(), bytes.end());
        rendered_version = version;
      } catch (const std::exception& e) {
        SetError(res, 500, std::string("cannot draw the frame: ") + e.what());
        return;
      }
    }
    if (jpeg.empty()) {
      res.set_header("Retry-After", "1");
      SetError(res, 503, "no frame yet");
      return;
    }
    res.set_header("X-Frame-Version", std::to_string(rendered_version));
    res.set_content(jpeg, "image/jpeg");
  }

  // One write of an event stream: what changed since `cursor`, or a keep-alive comment.
  bool StreamEvents(Cursor& cursor, httplib::DataSink& sink) {
    std::vector<LiveAttempt> attempts;
    std::vector<LiveEval> evals;
    std::vector<LiveCycle> cycles;
    std::vector<NumberedSample> samples;
    std::optional<json> status;
    bool closing = false;
    {
      std::unique_lock<std::mutex> lock(mutex);
      // Gather what comes within kStreamBatch of the last write into the next one.
      changed.wait_until(lock, cursor.last_write + kStreamBatch, [&] { return shared.closing; });
      changed.wait_for(lock, kStreamKeepAlive,
                       [&] { return shared.closing || shared.version != cursor.version; });
      const Shared& s = shared;
      cursor.version = s.version;
      closing = s.closing;
      if (s.status_version != cursor.status_version) {
        cursor.status_version = s.status_version;
        status = StatusEvent(s);
      }
      attempts = After(s.attempts, cursor.attempt);
      if (!attempts.empty()) cursor.attempt = attempts.back().attempt;
      if (cursor.evals < s.evals.size()) {
        evals.assign(s.evals.begin() + static_cast<long>(cursor.evals), s.evals.end());
        cursor.evals = s.evals.size();
      }
      cycles = After(s.cycles, cursor.cycle);
      if (!cycles.empty()) cursor.cycle = cycles.back().cycle;
      samples = After(s.samples, static_cast<long long>(cursor.sample_seq));
      if (!samples.empty()) cursor.sample_seq = samples.back().first;
    }
    std::string text;
    if (!cursor.hello) {
      cursor.hello = true;
      text += Event("hello", HelloEvent());
    }
    if (status) text += Event("status", *status);
    for (const LiveAttempt& a : attempts) text += Event("attempt", ToJson(a));
    for (const LiveEval& e : evals) text += Event("eval", ToJson(e));
    for (const LiveCycle& c : cycles) text += Event("cycle", ToJson(c));
    if (!samples.empty()) text += Event("samples", ToJsonArray(samples));
    if (closing) text += Event("end", json::object());
    if (text.empty()) text = ": keep-alive\n\n";
    cursor.last_write = Clock::now();
    if (!sink.write(text.data(), text.size())) return false;
    if (closing) sink.done();
    return true;
  }

  // GET PATH?since=N: the records of shared.*list numbered above N, as a JSON array.
  template <class List>
  void ServeAfter(const char* path, List Shared::*list) {
    http.Get(path, [this, list](const httplib::Request& req, httplib::Response& res) {
      const std::optional<long long> since = SinceOf(req);
      if (!since) return SetBadSince(res, req);
      std::lock_guard<std::mutex> lock(mutex);
      SetJson(res, ToJsonArray(After(shared.*list, *since)));
    });
  }

  // POST PATH from the page: refused (403) without the page's token, else `handle(res)`. A handler
  // with a content reader: the body (there is none to read) is not required, so a POST without
  // Content-Length is answered too.
  template <class Handle>
  void PostWithToken(const char* path, const char* what, Handle handle) {
    http.Post(path, [this, what, handle](const httplib::Request& req, httplib::Response& res,
                                         const httplib::ContentReader&) {
      if (!TokenOk(req)) {
        SetError(res, 403,
                 std::string("forbidden: ") + what + " needs the page's token in " + kTokenHeader);
        return;
      }
      handle(res);
    });
  }

  void Routes() {
    http.Get("/", [this](const httplib::Request&, httplib::Response& res) {
      std::string page = kLivePage;
      for (const auto& [placeholder, text] :
           {std::pair<std::string, std::string>{kTokenPlaceholder, token},
            {kHistoryPlaceholder, internal::JsonForScript(History())}}) {
        const std::size_t at = page.find(placeholder);
        if (at != std::string::npos) page.replace(at, placeholder.size(), text);
      }
      internal::SetBody(res, std::move(page), "text/html; charset=utf-8");
    });
    http.Get("/api/status",
             [this](const httplib::Request&, httplib::Response& res) { SetJson(res, Status()); });
    ServeAfter("/api/attempts", &Shared::attempts);
    http.Get("/api/evals", [this](const httplib::Request&, httplib::Response& res) {
      std::lock_guard<std::mutex> lock(mutex);
      SetJson(res, ToJsonArray(shared.evals));
    });
    ServeAfter("/api/cycles", &Shared::cycles);
    ServeAfter("/api/samples", &Shared::samples);
    http.Get("/frame.jpg",
             [this](const httplib::Request&, httplib::Response& res) { ServeFrame(res); });
    http.Get("/events", [this](const httplib::Request& req, httplib::Response& res) {
      const std::optional<long long> since = SinceOf(req);
      if (!since) return SetBadSince(res, req);
      const std::optional<long long> evals = SinceOf(req, "evals");
      if (!evals) return SetBadSince(res, req, "evals");
      const std::optional<long long> cycle = SinceOf(req, "cycle");
      if (!cycle) return SetBadSince(res, req, "cycle");
      const std::optional<long long> sample = SinceOf(req, "sample");
      if (!sample) return SetBadSince(res, req, "sample");
      if (streams.fetch_add(1) >= kMaxStreams) {
        streams.fetch_sub(1);
        SetError(res, 503, "too many event streams (at most " + std::to_string(kMaxStreams) + ")");
        return;
      }
      // A page goes on from the history it came with (History's cursor).
      auto cursor = std::make_shared<Cursor>();
      cursor->attempt = *since;
      cursor->evals = static_cast<std::size_t>(*evals);
      cursor->cycle = *cycle;
      cursor->sample_seq = static_cast<std::uint64_t>(*sample);
      res.set_chunked_content_provider(
          "text/event-stream",
          [this, cursor](std::size_t, httplib::DataSink& sink) {
            return StreamEvents(*cursor, sink);
          },
          [this](bool) { streams.fetch_sub(1); });
    });
    PostWithToken("/api/stop", "STOP", [this](httplib::Response& res) {
      if (!stop_enabled.load()) {
        SetError(res, 409, std::string("nothing to stop in gaitlab ") + ToString(mode));
        return;
      }
      // A stop the user asked for: information, not a warning.
      spdlog::info("live page: STOP pressed (the same stop as SIGINT)");
      hw::StopRequested().store(true, std::memory_order_release);
      SetJson(res, {{"stop", "requested"}});
    });
    PostWithToken("/api/step", "STEP", [this](httplib::Response& res) {
      std::atomic<bool>* release = step_release.load();
      if (release == nullptr) {
        SetError(res, 409, "STEP works under gaitlab real --step only");
        return;
      }
      release->store(true);
      SetJson(res, {{"step", "released"}});
    });
  }
};

LiveServer::LiveServer(const LiveOptions& options, LiveMode mode, std::string name)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.mode = mode;
  m.name = std::move(name);
  m.address = options.bind.empty() ? "127.0.0.1" : options.bind;
  in_addr parsed{};
  if (inet_pton(AF_INET, m.address.c_str(), &parsed) != 1) {
    throw std::invalid_argument(
        "--live-bind: expected a numeric IPv4 address such as 127.0.0.1, got '" + m.address + "'");
  }
  m.loopback = (ntohl(parsed.s_addr) >> 24) == 127;
  const std::optional<int> port = internal::ParsePort(options.port.value_or(""), "--live");
  internal::ConfigureServer(m.http, kServerThreads);
  m.http.new_task_queue = [] {
    return NewLimitedPool(kServerThreads, {kMaxRequestBytes, kRequestTimeout});
  };
  m.http.set_keep_alive_max_count(1);
  m.http.set_keep_alive_timeout(kKeepAliveTimeout_s);
  m.http.set_payload_max_length(kMaxBodyBytes);
  m.port = internal::BindPort(m.http, m.address, port, kDefaultLivePort, kLivePortsTried, "--live");
  m.url = "http://" + m.address + ":" + std::to_string(m.port) + "/";
  m.hosts = ServedHosts(m.address, m.port);
  internal::GuardHost(m.http, m.hosts, m.url);
  m.Routes();
}

LiveServer::~LiveServer() {
  Impl& m = *impl_;
  m.Move(true);
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.shared.closing = true;
    ++m.shared.version;
  }
  m.changed.notify_all();
  m.http.stop();
  if (m.thread.joinable()) m.thread.join();
}

void LiveServer::Serve(const std::string& status) {
  Impl& m = *impl_;
  PublishStatus(status);
  Flush();
  m.thread = std::thread([&m] {
    // Below the control and training loops: the HTTP threads (made by this one, so they inherit
    // it) yield the cores to them. Linux keeps a nice value per thread.
    ::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), kServerNice);
    m.http.listen_after_bind();
  });
  // Until it runs, stop() cannot end it: a command that fails at once must not hang at its end.
  for (int i = 0; i < kStartWaits && !m.http.is_running(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (m.loopback) {
    spdlog::info("live: {} (watch the run in a browser; Ctrl-C or the page's STOP ends it)", m.url);
  } else {
    spdlog::warn(
        "live: {} listens on {}, not on the loopback address: anyone who reaches it sees the "
        "page; it answers only to the Host names {}",
        m.url, m.address, HostList(m.hosts));
  }
}

const std::string& LiveServer::url() const {
  return impl_->url;
}
int LiveServer::port() const {
  return impl_->port;
}

void LiveServer::EnableStop() {
  impl_->stop_enabled.store(true);
  impl_->BumpStatus();
}

void LiveServer::EnableStep(std::atomic<bool>* release) {
  impl_->step_release.store(release);
  impl_->BumpStatus();
}

void LiveServer::PublishAttempt(const LiveAttempt& attempt) {
  impl_->out.attempts.push_back(attempt);
  impl_->out.dirty = true;
  impl_->Move(false);
}

void LiveServer::PublishEval(const LiveEval& eval) {
  impl_->out.evals.push_back(eval);
  impl_->out.dirty = true;
  impl_->Move(false);
}

void LiveServer::PublishCycle(const LiveCycle& cycle) {
  impl_->out.cycles.push_back(cycle);
  impl_->out.dirty = true;
  impl_->Move(false);
}

void LiveServer::PublishSample(const LiveSample& sample) {
  Impl::Outbox& out = impl_->out;
  // A server that has not taken samples for kMaxSamples steps keeps only the newest.
  if (out.samples.size() >= kMaxSamples) out.samples.erase(out.samples.begin());
  out.samples.push_back(sample);
  out.dirty = true;
  impl_->Move(false);
}

void LiveServer::PublishStatus(const std::string& state, const std::string& detail) {
  impl_->out.status.emplace(state, detail);
  impl_->out.dirty = true;
  impl_->Move(false);
}

bool LiveServer::frames_wanted() const {
  return Clock::now().time_since_epoch().count() <
         impl_->frames_wanted_until.load(std::memory_order_relaxed);
}

void LiveServer::PublishFrame(const render::EvalStep& step, bool new_trail,
                              const std::vector<render::GaitPoint>* plan) {
  Impl::Outbox& out = impl_->out;
  if (new_trail) out.trail.clear();
  if (plan != nullptr) {
    out.plan = *plan;
    out.plan_changed = true;
  }
  if (!frames_wanted()) return;
  if (out.trail.size() >= kMaxTrail) {
    out.trail.erase(out.trail.begin(), out.trail.begin() + kMaxTrail / 2);
  }
  out.trail.push_back(step);
  const Clock::time_point now = Clock::now();
  if (now - out.last_frame >= kFramePeriod) {
    out.last_frame = now;
    out.frame_due = true;
    out.dirty = true;
  }
  impl_->Move(false);
}

void LiveServer::PublishEnvFrame(const sim2d::TrackingEnv& env, const sim2d::StepResult& r,
                                 int label) {
  Impl::Outbox& out = impl_->out;
  const bool new_trail = r.info.step == 0;
  if (!frames_wanted()) {
    out.trail.clear();  // a page that comes back starts with a whole path
    return;
  }
  const sim2d::LimbState& limb = env.limb_state();
  render::EvalStep s;
  s.cycle = label;
  s.step = r.info.step;
  s.t_s = limb.t_s;
  s.stance = r.info.phase == sim2d::Phase::kStance;
  s.target_W = {r.info.target_W_m.x(), r.info.target_W_m.y()};
  for (int i = 0; i < 4; ++i) s.joints_W[i] = {limb.p_W_m[i].x(), limb.p_W_m[i].y()};
  s.ground_offset_m = r.info.ground_offset_m;
  for (int j = 0; j < 3; ++j) s.tau_nm[j] = r.info.tau_nm[j];
  if (env.ramp()) {
    s.ramp = {env.ramp()->x0_m, env.ramp()->base_m, env.ramp()->height_m, env.ramp()->run_m};
  }
  if (new_trail || r.info.ramp_appeared || out.plan_label != label) {
    std::vector<render::GaitPoint> plan;
    for (std::size_t i = 0; i < env.plan().size(); ++i) {
      const sim2d::GaitPoint& p = env.plan()[i];
      render::GaitPoint g;
      g.cycle = label;
      g.point = static_cast<int>(i);
      g.p_W = {p.p_W_m.x(), p.p_W_m.y()};
      g.stance = p.phase == sim2d::Phase::kStance;
      g.ramp = s.ramp;
      plan.push_back(g);
    }
    out.plan_label = label;
    PublishFrame(s, new_trail, &plan);
  } else {
    PublishFrame(s, false);
  }
}

void LiveServer::Flush() {
  impl_->Move(true);
}

std::unique_ptr<LiveServer> MaybeLiveServer(const LiveOptions& options, LiveMode mode,
                                            const std::string& name) {
  if (!options.enabled()) {
    if (!options.bind.empty()) throw std::invalid_argument("--live-bind: needs --live");
    return nullptr;
  }
  return std::make_unique<LiveServer>(options, mode, name);
}

}  // namespace app::live
