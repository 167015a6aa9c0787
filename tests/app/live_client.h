#pragma once
// Test helpers for `--live`: the URL a gaitlab process logs, an HTTP client on 127.0.0.1 only,
// and a reader of its server-sent events.

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include "tests/app/gaitlab_process.h"
#include "tests/app/real_rig.h"

// httplib.h includes <resolv.h>, whose `_res` macro would rewrite a parameter name in Eigen's
// headers (included after this one through hw/mit_protocol.h): the resolver state is not used here.
#undef _res

namespace gaitlab_test {

/// The port of the `live: http://127.0.0.1:PORT/` line in a console log, once it is there (0 if
/// it never comes or `process` ends first).
inline int WaitForLivePort(const std::filesystem::path& console, Background& process) {
  const std::regex line(R"(live: http://127\.0\.0\.1:([0-9]+)/)");
  int port = 0;
  WaitUntil([&] {
    std::smatch m;
    const std::string text = Slurp(console);
    if (std::regex_search(text, m, line)) port = std::stoi(m[1]);
    return port != 0 || !process.running();
  });
  return port;
}

/// A client of a live page on 127.0.0.1 (tests never reach another address).
inline std::unique_ptr<httplib::Client> LiveClient(int port) {
  auto client = std::make_unique<httplib::Client>("127.0.0.1", port);
  client->set_connection_timeout(5);
  client->set_read_timeout(10);
  return client;
}

inline nlohmann::json GetJson(httplib::Client& client, const std::string& path) {
  const httplib::Result r = client.Get(path.c_str());
  if (!r || r->status != 200) {
    ADD_FAILURE() << "GET " << path << ": " << (r ? std::to_string(r->status) : "no answer");
    return nullptr;
  }
  return nlohmann::json::parse(r->body);
}

/// The page's per-run token (its `gaitlab-token` meta tag), "" if not found.
inline std::string PageToken(const std::string& page) {
  std::smatch m;
  const std::regex meta(R"re(name="gaitlab-token" content="([0-9a-f]+)")re");
  return std::regex_search(page, m, meta) ? m[1].str() : "";
}

/// One server-sent event.
struct LiveEvent {
  std::string name;
  nlohmann::json data;
};

/// Reads GET /events, handing each event to `on_event` until it returns false or the stream
/// ends; returns whether the stream answered.
inline bool ReadEvents(httplib::Client& client,
                       const std::function<bool(const LiveEvent&)>& on_event) {
  std::string buffer;
  bool go_on = true;
  const httplib::Result r = client.Get("/events", [&](const char* data, size_t length) {
    buffer.append(data, length);
    for (std::size_t end; go_on && (end = buffer.find("\n\n")) != std::string::npos;) {
      const std::string block = buffer.substr(0, end);
      buffer.erase(0, end + 2);
      LiveEvent event;
      std::string payload;
      std::istringstream lines(block);
      for (std::string l; std::getline(lines, l);) {
        if (l.rfind("event: ", 0) == 0) event.name = l.substr(7);
        if (l.rfind("data: ", 0) == 0) payload += l.substr(6);
      }
      if (event.name.empty()) continue;  // a keep-alive comment
      event.data = nlohmann::json::parse(payload);
      go_on = on_event(event);
    }
    return go_on;
  });
  // Stopping the stream by hand ends the request with a "canceled" error: that is an answer.
  return r || r.error() == httplib::Error::Canceled;
}

}  // namespace gaitlab_test
