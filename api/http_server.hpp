#pragma once
// The HTTP/1.1 server (Boost.Beast): REST routes through api::Router and the server-sent event
// stream GET /v1/events (monotonic ids; a `snapshot` event first on every (re)subscribe, then
// every event after Last-Event-ID, paged from the journal with no gap, then live events; a
// comment line every 15 s keeps proxies open). Listens on TCP and optionally on a Unix socket.
// Beast stays inside http_server.cpp.
//
// Threads: the I/O threads only read, write and time out connections, and answer
// POST /v1/cell/estop themselves; every other request runs on a pool of handler threads, so an
// e-stop never waits behind a plugin load or a journal write. Limits (ServerOptions) bound what
// one client can hold: connections, event streams, header size, the time to send a request,
// the idle time of a kept-alive connection, and how far an event stream may fall behind.

#include <memory>
#include <string>

#include "api/router.hpp"
#include "core/common/error.hpp"
#include "core/config/cell_config.hpp"

namespace rfgrasp::api {

struct ServerOptions {
  std::string listen = "127.0.0.1:8080";  ///< HOST:PORT; port 0 picks a free one
  std::string unix_socket;                ///< empty: none
  int threads = 2;                        ///< handler threads
  int io_threads = 1;
  /// Connections, event streams, header and body sizes, timeouts, how far a stream may fall
  /// behind (the cell config's api.limits; max_queued_tasks is the task service's).
  config::ApiLimits limits;
  double heartbeat_s = 15.0;
};

/// What the server makes of the bytes of one request, without a socket (the HTTP fuzz target
/// and the sessions share it): the request, or the refusal the server sends, or neither while
/// the bytes end before the request does.
struct ParsedRequest {
  std::optional<HttpRequest> request;
  std::optional<HttpResponse> refusal;
  bool head = false;  ///< a HEAD request: the answer carries no body
  bool keep_alive = false;
};
ParsedRequest parseRequest(const std::string& bytes, const ServerOptions& limits);

class HttpServer {
 public:
  /// Binds and starts serving on background threads; errors name the address.
  static Expected<std::unique_ptr<HttpServer>> start(Router& router, const ServerOptions& options);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// The TCP port actually bound.
  [[nodiscard]] int port() const;
  /// The listener's state (what /healthz reports): accepting is false while accept() fails.
  [[nodiscard]] ListenerHealth health() const;
  /// Stops accepting, closes every connection (event streams included) and joins the threads.
  void stop();

 private:
  struct Impl;
  explicit HttpServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfgrasp::api
