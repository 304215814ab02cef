#pragma once
// REST routing over a Service, independent of the socket library: a request in, a response out.
// The HTTP server (http_server.cpp) adapts Beast to this and handles the event stream itself.
// Errors are application/problem+json (RFC 7807). No request makes handle() throw: whatever a
// handler throws is logged and answered 500, and the router goes on.

#include <atomic>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "api/auth.hpp"
#include "api/camera_image.hpp"
#include "api/http_types.hpp"
#include "api/request_guard.hpp"
#include "api/service.hpp"
#include "api/static_assets.hpp"

namespace rfgrasp::api {

/// How the listener is doing, for /healthz (the HTTP server reports it).
struct ListenerHealth {
  bool accepting = true;   ///< false while accept() fails (out of file descriptors)
  long accept_errors = 0;  ///< since start
  std::string last_error;
  int connections = 0;
  int event_streams = 0;
};

class Router {
 public:
  Router(Service& service, Authorizer auth, std::string openapi_yaml, GuardOptions guard = {})
      : service_(service),
        auth_(std::move(auth)),
        openapi_(std::move(openapi_yaml)),
        guard_(std::move(guard)) {}

  /// Answers one request; never throws.
  HttpResponse handle(const HttpRequest& request);

  /// For the event stream: the guard and a viewer's token for GET /v1/events; an error
  /// response or empty.
  std::optional<HttpResponse> authorizeEvents(const HttpRequest& request);

  /// Whether `request` is POST /v1/cell/estop: the server answers it on a path of its own.
  static bool isEmergencyStop(const HttpRequest& request);

  /// What /healthz says of the listener (set by the server; none: not reported).
  void setListenerProbe(std::function<ListenerHealth()> probe) { probe_ = std::move(probe); }

  /// The dashboard's files at / and /dashboard/<file>; none (the default): those paths are 404.
  /// Not owned; it outlives the router.
  void setDashboard(const StaticAssets* assets) { assets_ = assets; }
  /// The camera's newest frame for GET /v1/camera/latest.jpg; none (the default): 404 as before
  /// any frame. Not owned; it outlives the router.
  void setCameraImages(CameraImages* images) { images_ = images; }

  [[nodiscard]] Service& service() { return service_; }

 private:
  HttpResponse route(const HttpRequest& request);
  std::optional<HttpResponse> authorize(const HttpRequest& request, Role needed);
  HttpResponse latestCameraImage(const HttpRequest& request);
  Service& service_;
  Authorizer auth_;
  std::string openapi_;
  RequestGuard guard_;
  std::function<ListenerHealth()> probe_;
  const StaticAssets* assets_ = nullptr;
  CameraImages* images_ = nullptr;
};

HttpResponse problem(int status, const std::string& title, const std::string& detail);
HttpResponse problemFrom(const Error& e);

/// Splits "/a/b?x=1&y=2" into path and decoded query parameters.
std::pair<std::string, std::map<std::string, std::string>> splitTarget(const std::string& target);

/// A Last-Event-ID header value: a non-negative decimal id; empty when it is not one.
std::optional<std::int64_t> parseEventId(const std::string& value);

}  // namespace rfgrasp::api
