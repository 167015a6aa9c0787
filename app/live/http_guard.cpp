#include "app/live/http_guard.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <memory>
#include <stdexcept>

#include <sys/socket.h>
#include <unistd.h>

#include "app/live/live_options.h"

namespace app::live::internal {
namespace {

constexpr time_t kKeepAliveTimeout_s = 2;
constexpr time_t kSocketTimeout_s = 5;
constexpr int kMaxPort = 65535;

}  // namespace

void ConfigureServer(httplib::Server& http, int threads) {
  http.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  // SO_REUSEADDR (a restart may bind a port in TIME_WAIT) but not httplib's SO_REUSEPORT, with
  // which a second gaitlab could bind the same port and be handed half of the first one's pages.
  http.set_socket_options([](socket_t sock) {
    const int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  http.set_keep_alive_timeout(kKeepAliveTimeout_s);
  http.set_read_timeout(kSocketTimeout_s);
  http.set_write_timeout(kSocketTimeout_s);
  http.set_default_headers({{"Cache-Control", "no-store"},
                            {"X-Content-Type-Options", "nosniff"},
                            {"X-Frame-Options", "DENY"},
                            {"Referrer-Policy", "no-referrer"},
                            {"Content-Security-Policy", kContentSecurityPolicy}});
}

std::optional<int> ParsePort(const std::string& text, const std::string& flag) {
  if (text.empty()) return std::nullopt;
  const bool digits = text.size() <= 5 && std::all_of(text.begin(), text.end(),
                                                      [](char c) { return c >= '0' && c <= '9'; });
  const int port = digits ? std::stoi(text) : -1;
  if (port < 0 || port > kMaxPort) {
    throw std::invalid_argument(flag +
                                ": expected a port number 0-65535 (0: any free port), got '" +
                                text + "' (" + flag + " takes the word after it as its PORT: put " +
                                flag + " after the other arguments, or write " + flag + "=PORT)");
  }
  return port;
}

int BindPort(httplib::Server& http, const std::string& address, std::optional<int> port,
             int default_port, int ports_tried, const std::string& flag) {
  if (!port) {
    for (int p = default_port; p < default_port + ports_tried; ++p) {
      if (http.bind_to_port(address, p)) return p;
    }
    throw std::runtime_error(flag + ": ports " + std::to_string(default_port) + "-" +
                             std::to_string(default_port + ports_tried - 1) + " on " + address +
                             " are all in use (give " + flag + " PORT, or " + flag + " 0)");
  }
  if (*port == 0) {
    const int bound = http.bind_to_any_port(address);
    if (bound <= 0) throw std::runtime_error(flag + ": cannot listen on " + address);
    return bound;
  }
  if (!http.bind_to_port(address, *port)) {
    throw std::runtime_error(flag + ": cannot listen on " + address + ":" + std::to_string(*port) +
                             " (in use? give another port, or " + flag + " 0 for any free one)");
  }
  return *port;
}

void GuardHost(httplib::Server& http, std::vector<std::string> hosts, const std::string& url) {
  http.set_pre_routing_handler(
      [hosts = std::move(hosts), url](const httplib::Request& req, httplib::Response& res) {
        std::string host = req.get_header_value("Host");
        std::transform(host.begin(), host.end(), host.begin(),
                       [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        if (std::find(hosts.begin(), hosts.end(), host) != hosts.end()) {
          return httplib::Server::HandlerResponse::Unhandled;
        }
        // Not the list of names: a rebinding page reads this answer.
        SetError(res, 403, "forbidden: this server answers to " + url + " only");
        return httplib::Server::HandlerResponse::Handled;
      });
}

void SetBody(httplib::Response& res, std::string body, const char* content_type) {
  // A provider of known length is sent as it is (httplib compresses set_content's bodies and
  // chunked providers only).
  auto shared = std::make_shared<const std::string>(std::move(body));
  res.set_content_provider(
      shared->size(), content_type,
      [shared](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
        return sink.write(shared->data() + offset, length);
      });
}

void SetJson(httplib::Response& res, const nlohmann::json& j) {
  SetBody(res, j.dump(), "application/json");
}

void SetError(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(message + "\n", "text/plain; charset=utf-8");
}

std::string JsonForScript(const nlohmann::json& j) {
  std::string text = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  // '<' occurs in JSON only inside strings, where \u003c means the same: no "</script>" or
  // "<!--" can end or bend the element.
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace app::live::internal

namespace app::live {

std::vector<std::string> ServedHosts(const std::string& address, int port) {
  std::vector<std::string> names = {address, "127.0.0.1", "localhost"};
  // The machine's own name, and its mDNS form (no look-up: starting a page asks no resolver).
  std::array<char, 256> host{};
  if (::gethostname(host.data(), host.size() - 1) == 0 && host[0] != '\0') {
    names.emplace_back(host.data());
    names.emplace_back(std::string(host.data()) + ".local");
  }
  std::vector<std::string> hosts;
  for (std::string name : names) {
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    name += ":" + std::to_string(port);
    if (std::find(hosts.begin(), hosts.end(), name) == hosts.end()) hosts.push_back(name);
  }
  return hosts;
}

}  // namespace app::live
