#pragma once
/// What the two servers of app/live (the live page, `gaitlab view`) set up alike: the HTTP
/// server's threads, timeouts and security headers, binding a port, and the Host check against
/// DNS rebinding. Internal to app_live (httplib inside): no other module includes it.

#include <optional>
#include <string>
#include <vector>

#include <httplib.h>
#include <nlohmann/json.hpp>

namespace app::live::internal {

/// The pages load nothing from anywhere else, and no other page may frame them (a framed page
/// could be clicked on blindly).
inline constexpr const char* kContentSecurityPolicy =
    "default-src 'none'; img-src 'self'; style-src 'unsafe-inline'; script-src 'unsafe-inline'; "
    "connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'";

/// `threads` HTTP threads; SO_REUSEADDR without SO_REUSEPORT; short timeouts; no caching, no
/// sniffing, no framing, no referrer, kContentSecurityPolicy.
void ConfigureServer(httplib::Server& http, int threads);

/// "" → nullopt (the default port); digits 0–65535 → the port. @throws std::invalid_argument
/// naming `flag` ("--live", "--port"), and that it took the next word (`run --live tiny.yaml`).
std::optional<int> ParsePort(const std::string& text, const std::string& flag);

/// Binds `address`: at `port`, at any free port for 0, or for nullopt at `default_port` or the
/// next free one of the `ports_tried` from there. Returns the port bound. @throws
/// std::runtime_error naming `flag` when it cannot.
int BindPort(httplib::Server& http, const std::string& address, std::optional<int> port,
             int default_port, int ports_tried, const std::string& flag);

/// Refuses (403) every request whose Host header, in lower case, is not one of `hosts` (lower
/// case, as ServedHosts gives them), on every address: a page of another site whose name resolves
/// here would otherwise be same-origin with this one. The refusal names `url` only (a rebinding
/// page reads it).
void GuardHost(httplib::Server& http, std::vector<std::string> hosts, const std::string& url);

/// `body` as the response, never compressed: httplib would compress it with brotli at its
/// slowest quality for a browser that accepts it (seconds for a page with a long history, at
/// the server threads' nice 10 on a busy machine); on loopback the bytes cost nothing.
void SetBody(httplib::Response& res, std::string body, const char* content_type);
void SetJson(httplib::Response& res, const nlohmann::json& j);
void SetError(httplib::Response& res, int status, const std::string& message);

/// `j` as text that can stand inside an HTML <script> element (every '<' written \u003c).
std::string JsonForScript(const nlohmann::json& j);

}  // namespace app::live::internal
