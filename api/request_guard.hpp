#pragma once
// What a request must show before any route sees it, independent of the token: that it is meant
// for this daemon and not forged by a web page. A browser can be made to send a request to
// 127.0.0.1 from any site (a cross-site form POST: CSRF), or to reach it under the site's own
// name after a DNS rebinding; neither can set a Host naming this daemon, send a non-simple
// Content-Type such as application/json without a preflight, or hide its Origin. So:
//   - Host (required by HTTP/1.1) names the listen address, localhost, a loopback address or a
//     configured name;
//   - Origin, when a browser sends one, is http(s)://<such a host>[:port];
//   - a request with a body declares Content-Type: application/json.
// Header values are checked for their bytes too (the API's headers are ASCII text).

#include <optional>
#include <string>
#include <vector>

#include "api/http_types.hpp"

namespace rfgrasp::api {

struct GuardOptions {
  bool enabled = true;                     ///< the Host / Origin / Content-Type checks
  std::string listen_host;                 ///< the listen address's host (accepted as a Host)
  std::vector<std::string> allowed_hosts;  ///< more accepted names
  std::size_t max_authorization_bytes = 1024;
};

class RequestGuard {
 public:
  explicit RequestGuard(GuardOptions options) : options_(std::move(options)) {}

  /// The refusal for `request`, or empty when it may go on to the routes. `needs_json_body`:
  /// whether this route reads a JSON body (the e-stop takes any).
  [[nodiscard]] std::optional<HttpResponse> check(const HttpRequest& request,
                                                  bool needs_json_body) const;

 private:
  [[nodiscard]] bool hostAllowed(const std::string& host_without_port) const;
  GuardOptions options_;
};

/// Whether a listen address "HOST:PORT" binds loopback only (127.0.0.0/8, [::1], localhost).
bool isLoopbackListen(const std::string& listen);

/// The host of a listen address "HOST:PORT" or "[V6]:PORT", brackets removed.
std::string listenHost(const std::string& listen);

/// Whether every byte is printable ASCII or a space/tab (what a header value of this API holds).
bool isPrintableAscii(const std::string& s);

/// `s` cut to `max_chars` with "..." appended when longer: echoed input never floods a message.
std::string clip(const std::string& s, std::size_t max_chars = 64);

}  // namespace rfgrasp::api
