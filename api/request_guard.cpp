#include "api/request_guard.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

#include "api/router.hpp"

namespace rfgrasp::api {

namespace {

bool isDigit(char c) { return c >= '0' && c <= '9'; }

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// "host", "host:port", "[v6]" or "[v6]:port" -> the host in lower case, brackets kept for v6;
// empty when malformed.
std::string hostOf(const std::string& authority) {
  if (authority.empty()) return {};
  if (authority.front() == '[') {
    const auto close = authority.find(']');
    if (close == std::string::npos) return {};
    const std::string rest = authority.substr(close + 1);
    if (!rest.empty() && (rest[0] != ':' || rest.size() == 1 ||
                          !std::all_of(rest.begin() + 1, rest.end(), isDigit))) {
      return {};
    }
    return lower(authority.substr(0, close + 1));
  }
  const auto colon = authority.find(':');
  if (colon != std::string::npos) {
    const std::string port = authority.substr(colon + 1);
    if (port.empty() || !std::all_of(port.begin(), port.end(), isDigit)) return {};
  }
  return lower(authority.substr(0, colon));
}

bool isLoopbackName(const std::string& h) {
  if (h == "localhost" || h == "[::1]") return true;
  // 127.0.0.0/8 in dotted form.
  if (h.rfind("127.", 0) != 0) return false;
  int dots = 0;
  for (char c : h) {
    if (c == '.') {
      ++dots;
    } else if (!isDigit(c)) {
      return false;
    }
  }
  return dots == 3;
}

}  // namespace

std::string listenHost(const std::string& listen) {
  std::string host = listen.substr(0, listen.rfind(':'));
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  return host;
}

bool isLoopbackListen(const std::string& listen) {
  const std::string host = lower(listenHost(listen));
  return host == "::1" || isLoopbackName(host);
}

bool isPrintableAscii(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char ch) {
    const auto c = static_cast<unsigned char>(ch);
    return (c >= 0x20 && c < 0x7f) || c == '\t';
  });
}

std::string clip(const std::string& s, std::size_t max_chars) {
  if (s.size() <= max_chars) return s;
  return s.substr(0, max_chars) + "...";
}

bool RequestGuard::hostAllowed(const std::string& h) const {
  if (h.empty()) return false;
  if (isLoopbackName(h)) return true;
  std::string listen = lower(options_.listen_host);
  if (listen.find(':') != std::string::npos && listen.front() != '[') listen = "[" + listen + "]";
  if (h == listen) return true;
  return std::any_of(options_.allowed_hosts.begin(), options_.allowed_hosts.end(),
                     [&](const std::string& a) { return lower(a) == h; });
}

std::optional<HttpResponse> RequestGuard::check(const HttpRequest& r, bool needs_json_body) const {
  // Bytes first: nothing below may echo or store a value that is not text. A request target
  // is ASCII (RFC 3986); other bytes travel percent-encoded.
  for (char ch : r.target) {
    const auto c = static_cast<unsigned char>(ch);
    if (c <= 0x20 || c >= 0x7f) {
      return problem(400, "Bad Request",
                     "the request target must be ASCII; percent-encode other bytes");
    }
  }
  for (const auto& [name, value] : r.headers) {
    if (!isPrintableAscii(value)) {
      return problem(400, "Bad Request",
                     fmt::format("header {}: expected printable ASCII text", clip(name)));
    }
  }
  if (r.header("authorization").size() > options_.max_authorization_bytes) {
    return problem(431, "Request Header Fields Too Large",
                   fmt::format("Authorization: at most {} bytes (Bearer and a token)",
                               options_.max_authorization_bytes));
  }
  if (!options_.enabled) return std::nullopt;
  if (!r.has("host")) {
    return problem(400, "Bad Request", "Host: required (HTTP/1.1), e.g. 'Host: localhost'");
  }
  const std::string host = hostOf(r.header("host"));
  if (!hostAllowed(host)) {
    return problem(421, "Misdirected Request",
                   fmt::format("Host '{}' does not name this daemon; use its listen address or "
                               "localhost (more names: api.allowed_hosts)",
                               clip(r.header("host"))));
  }
  if (r.has("origin")) {
    const std::string origin = lower(r.header("origin"));
    std::string authority;
    for (const char* scheme : {"http://", "https://"}) {
      if (origin.rfind(scheme, 0) == 0) authority = origin.substr(std::string(scheme).size());
    }
    if (authority.empty() || authority.find('/') != std::string::npos ||
        !hostAllowed(hostOf(authority))) {
      return problem(403, "Forbidden",
                     fmt::format("Origin '{}' is not this daemon's: requests from other web "
                                 "sites are refused",
                                 clip(r.header("origin"))));
    }
  }
  if (r.header("sec-fetch-site") == "cross-site") {
    return problem(403, "Forbidden", "a cross-site request from a browser is refused");
  }
  if (needs_json_body && (!r.body.empty() || r.has("content-type"))) {
    std::string type = lower(r.header("content-type"));
    type = type.substr(0, type.find(';'));
    while (!type.empty() && (type.back() == ' ' || type.back() == '\t')) type.pop_back();
    if (type != "application/json") {
      return problem(415, "Unsupported Media Type",
                     fmt::format("Content-Type: expected application/json, got '{}'",
                                 clip(r.header("content-type"))));
    }
  }
  return std::nullopt;
}

}  // namespace rfgrasp::api
