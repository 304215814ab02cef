#pragma once
// The HTTP/1.1 server (Boost.Beast): REST routes through api::Router and the server-sent event
// stream GET /v1/events (monotonic ids; a `snapshot` event first on every (re)subscribe, then the
// events after Last-Event-ID, then live events; a comment line every 15 s keeps proxies open).
// Listens on TCP and optionally on a Unix socket. Beast stays inside http_server.cpp.

#include <memory>
#include <string>

#include "api/router.hpp"
#include "core/common/error.hpp"

namespace rfgrasp::api {

struct ServerOptions {
  std::string listen = "127.0.0.1:8080";  ///< HOST:PORT; port 0 picks a free one
  std::string unix_socket;                 ///< empty: none
  int threads = 2;
  std::size_t max_body_bytes = 1 << 20;
  double heartbeat_s = 15.0;
};

class HttpServer {
 public:
  /// Binds and starts serving on background threads; errors name the address.
  static Expected<std::unique_ptr<HttpServer>> start(Router& router, const ServerOptions& options);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  /// The TCP port actually bound.
  [[nodiscard]] int port() const;
  /// Stops accepting, closes every connection (event streams included) and joins the threads.
  void stop();

 private:
  struct Impl;
  explicit HttpServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfgrasp::api
