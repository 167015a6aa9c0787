#pragma once
// Headless Chromium driven over the DevTools protocol on a pipe (--remote-debugging-pipe: commands
// in on fd 3, answers out on fd 4, each JSON message ended by a NUL byte), for tests that look at a
// page as a person would: load it, wait for what it shows, take screenshots. Chromium runs with
// every address but loopback sent to a dead proxy and no name resolving, so it reaches nothing but
// the page under test.

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <fcntl.h>
#include <nlohmann/json.hpp>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/app/gaitlab_process.h"
#include "tests/app/real_rig.h"

extern char** environ;

namespace gaitlab_test {

/// The chromium binary on PATH (Debian's `chromium`), or nullopt.
inline std::optional<std::filesystem::path> FindChromium() {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  for (std::size_t at = 0; at <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', at), dirs.size());
    for (const char* name : {"chromium", "chromium-browser"}) {
      const std::filesystem::path candidate =
          std::filesystem::path(dirs.substr(at, end - at)) / name;
      if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    }
    at = end + 1;
  }
  return std::nullopt;
}

inline std::vector<unsigned char> DecodeBase64(const std::string& text) {
  std::vector<unsigned char> out;
  unsigned buffer = 0;
  int bits = 0;
  for (const char c : text) {
    int v = -1;
    if (c >= 'A' && c <= 'Z') v = c - 'A';
    if (c >= 'a' && c <= 'z') v = c - 'a' + 26;
    if (c >= '0' && c <= '9') v = c - '0' + 52;
    if (c == '+') v = 62;
    if (c == '/') v = 63;
    if (v < 0) continue;  // padding
    buffer = (buffer << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((buffer >> bits) & 0xFF));
    }
  }
  return out;
}

/// One headless Chromium with one page, `width` × `height` CSS pixels at scale 1.
class Chromium {
 public:
  Chromium(const std::filesystem::path& binary, const std::filesystem::path& dir, int width,
           int height)
      : profile_(dir / "chromium-profile") {
    std::signal(SIGPIPE, SIG_IGN);  // a browser that died fails a write instead
    int to_chromium[2], from_chromium[2];
    if (::pipe(to_chromium) != 0 || ::pipe(from_chromium) != 0) {
      ADD_FAILURE() << "pipe";
      return;
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, to_chromium[0], 3);
    posix_spawn_file_actions_adddup2(&actions, from_chromium[1], 4);
    const std::string log = (dir / "chromium.log").string();
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    const std::string user_data = "--user-data-dir=" + profile_.string();
    std::vector<std::string> args = {
        binary.string(), "--headless=new",
        "--no-sandbox",  // tests run as root
        "--disable-gpu", "--remote-debugging-pipe", user_data, "--no-first-run",
        "--no-default-browser-check", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--disable-extensions",
        "--disable-default-apps", "--mute-audio",
        // Nothing but loopback: other hosts go to a dead proxy and
        // no name resolves.
        "--proxy-server=127.0.0.1:9", "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
        "about:blank"};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
    ::close(to_chromium[0]);
    ::close(from_chromium[1]);
    in_ = to_chromium[1];
    out_ = from_chromium[0];
    if (pid_ <= 0) {
      ADD_FAILURE() << "cannot start " << binary;
      return;
    }
    const nlohmann::json target = Call("Target.createTarget", {{"url", "about:blank"}});
    if (!target.contains("targetId")) return;
    const nlohmann::json attached =
        Call("Target.attachToTarget", {{"targetId", target["targetId"]}, {"flatten", true}});
    session_ = attached.value("sessionId", "");
    Call("Emulation.setDeviceMetricsOverride",
         {{"width", width}, {"height", height}, {"deviceScaleFactor", 1}, {"mobile", false}},
         session_);
  }
  Chromium(const Chromium&) = delete;
  Chromium& operator=(const Chromium&) = delete;
  ~Chromium() {
    if (pid_ > 0) {
      Call("Browser.close", nlohmann::json::object());
      if (!WaitUntil(
              [&] {
                int status = 0;
                return ::waitpid(pid_, &status, WNOHANG) == pid_;
              },
              std::chrono::seconds(10))) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, nullptr, 0);
      }
    }
    if (in_ >= 0) ::close(in_);
    if (out_ >= 0) ::close(out_);
    std::error_code ec;
    std::filesystem::remove_all(profile_, ec);
  }

  bool ok() const { return pid_ > 0 && !session_.empty(); }

  void Navigate(const std::string& url) { Call("Page.navigate", {{"url", url}}, session_); }

  /// The value of a JavaScript expression in the page (null on an exception).
  nlohmann::json Evaluate(const std::string& expression) {
    const nlohmann::json r =
        Call("Runtime.evaluate", {{"expression", expression}, {"returnByValue", true}}, session_);
    if (!r.contains("result") || r.contains("exceptionDetails")) return nullptr;
    return r["result"].value("value", nlohmann::json(nullptr));
  }

  /// Moves the mouse to (x, y) CSS pixels of the viewport, as a person's pointer would: the
  /// page gets a real mousemove there.
  void MoveMouse(double x, double y) {
    Call("Input.dispatchMouseEvent", {{"type", "mouseMoved"}, {"x", x}, {"y", y}}, session_);
  }

  /// A PNG of the page as shown now.
  std::vector<unsigned char> Screenshot() {
    const nlohmann::json r = Call("Page.captureScreenshot", {{"format", "png"}}, session_);
    return DecodeBase64(r.value("data", ""));
  }

 private:
  // Sends a command and waits (kPatience at most) for its answer; events in between are skipped.
  nlohmann::json Call(const std::string& method, const nlohmann::json& params,
                      const std::string& session = "") {
    nlohmann::json message = {{"id", ++id_}, {"method", method}, {"params", params}};
    if (!session.empty()) message["sessionId"] = session;
    const std::string text = message.dump() + '\0';
    if (::write(in_, text.data(), text.size()) != static_cast<ssize_t>(text.size())) {
      ADD_FAILURE() << "chromium: cannot send " << method;
      return nlohmann::json::object();
    }
    const Clock::time_point give_up = Clock::now() + kPatience;
    for (;;) {
      for (std::size_t end; (end = buffer_.find('\0')) != std::string::npos;) {
        const nlohmann::json answer = nlohmann::json::parse(buffer_.substr(0, end), nullptr, false);
        buffer_.erase(0, end + 1);
        if (answer.is_object() && answer.value("id", -1) == id_) {
          if (answer.contains("error")) ADD_FAILURE() << method << ": " << answer["error"].dump();
          return answer.value("result", nlohmann::json::object());
        }
      }
      pollfd p{out_, POLLIN, 0};
      if (Clock::now() > give_up || ::poll(&p, 1, 1000) < 0) break;
      if (!(p.revents & (POLLIN | POLLHUP))) continue;
      char chunk[1 << 16];
      const ssize_t n = ::read(out_, chunk, sizeof chunk);
      if (n <= 0) break;
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
    if (method != "Browser.close") ADD_FAILURE() << "chromium: no answer to " << method;
    return nlohmann::json::object();
  }

  std::filesystem::path profile_;
  pid_t pid_ = -1;
  int in_ = -1, out_ = -1;
  int id_ = 0;
  std::string session_;
  std::string buffer_;
};

}  // namespace gaitlab_test
