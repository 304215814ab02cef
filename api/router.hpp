#pragma once
// REST routing over a Service, independent of the socket library: a request in, a response out.
// The HTTP server (http_server.cpp) adapts Beast to this and handles the event stream itself.
// Errors are application/problem+json (RFC 7807).

#include <map>
#include <string>

#include "api/auth.hpp"
#include "api/service.hpp"

namespace rfgrasp::api {

struct HttpRequest {
  std::string method;  ///< "GET", "POST", ...
  std::string target;  ///< path and query, e.g. "/v1/tasks?state=queued"
  std::map<std::string, std::string> headers;  ///< names in lower case
  std::string body;
  [[nodiscard]] std::string header(const std::string& lower_name) const {
    auto it = headers.find(lower_name);
    return it == headers.end() ? std::string() : it->second;
  }
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::map<std::string, std::string> headers;
};

class Router {
 public:
  Router(Service& service, Authorizer auth, std::string openapi_yaml)
      : service_(service), auth_(std::move(auth)), openapi_(std::move(openapi_yaml)) {}

  HttpResponse handle(const HttpRequest& request);

  /// For the event stream: authorizes a GET /v1/events (viewer); an error response or empty.
  std::optional<HttpResponse> authorizeEvents(const HttpRequest& request);

  [[nodiscard]] Service& service() { return service_; }

 private:
  std::optional<HttpResponse> authorize(const HttpRequest& request, Role needed);
  Service& service_;
  Authorizer auth_;
  std::string openapi_;
};

HttpResponse problem(int status, const std::string& title, const std::string& detail);
HttpResponse problemFrom(const Error& e);

/// Splits "/a/b?x=1&y=2" into path and decoded query parameters.
std::pair<std::string, std::map<std::string, std::string>> splitTarget(const std::string& target);

}  // namespace rfgrasp::api
