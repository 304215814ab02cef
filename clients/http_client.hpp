#pragma once
// A small blocking HTTP/1.1 client for rfgraspd (rfgraspctl and the end-to-end tests): one
// request per connection over TCP, and a reader for the server-sent event stream.

#include <functional>
#include <map>
#include <string>

#include "core/common/error.hpp"

namespace rfgrasp::client {

struct Response {
  int status = 0;
  std::map<std::string, std::string> headers;  ///< lower-case names
  std::string body;
};

struct Endpoint {
  std::string host = "127.0.0.1";
  int port = 8080;
  std::string token;  ///< bearer token, empty for none
  double timeout_s = 30.0;
};

/// Parses "http://HOST:PORT" (the only scheme served).
Expected<Endpoint> parseUrl(const std::string& url);

Expected<Response> request(const Endpoint& ep, const std::string& method, const std::string& target,
                           const std::string& body = "",
                           const std::map<std::string, std::string>& headers = {});

/// One server-sent event.
struct Event {
  std::string id, type, data;
};

/// Reads GET /v1/events, calling `on_event` for each event until it returns false, the stream
/// ends, or the timeout passes. `last_event_id` > 0 resumes after that id.
Expected<void> readEvents(const Endpoint& ep, long long last_event_id,
                          const std::function<bool(const Event&)>& on_event);

}  // namespace rfgrasp::client
