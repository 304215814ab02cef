#include "api/http_server.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <thread>

#include "api/codecs.hpp"
#include "api/http_session.hpp"
#include "api/http_wire.hpp"

namespace rfgrasp::api {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;
using unix_stream = asio::local::stream_protocol;
using wire::Closable;
using wire::Registry;
using wire::Session;

struct HttpServer::Impl {
  asio::io_context io;
  Router& router;
  ServerOptions options;
  Registry registry;
  asio::thread_pool handlers;
  std::optional<tcp::acceptor> tcp_acceptor;
  std::optional<unix_stream::acceptor> unix_acceptor;
  asio::steady_timer tcp_backoff{io}, unix_backoff{io};
  std::vector<std::thread> threads;
  int port = 0;
  bool stopped = false;
  std::atomic<bool> stopping{false};
  mutable std::mutex health_mutex;
  ListenerHealth health;

  Impl(Router& r, ServerOptions o)
      : router(r), options(std::move(o)), handlers(std::max(1, options.threads)) {}

  // An accept that failed (out of descriptors: EMFILE, ENFILE) is retried after a back-off
  // that grows to 1 s; the loop never stops while the server runs.
  template <typename Acceptor>
  void onAcceptError(const beast::error_code& ec, asio::steady_timer& backoff,
                     std::chrono::milliseconds& delay, Acceptor&& rearm) {
    {
      std::lock_guard lock(health_mutex);
      health.accepting = false;
      ++health.accept_errors;
      health.last_error = ec.message();
    }
    spdlog::error("accept failed ({}); retrying in {} ms", ec.message(), delay.count());
    backoff.expires_after(delay);
    delay = std::min(delay * 2, std::chrono::milliseconds(1000));
    backoff.async_wait([this, rearm](beast::error_code e) {
      if (!e && !stopping) rearm();
    });
  }
  void accepted(std::chrono::milliseconds& delay) {
    delay = std::chrono::milliseconds(50);
    std::lock_guard lock(health_mutex);
    health.accepting = true;
  }

  template <typename Socket>
  void serve(Socket s) {
    if (registry.size() >= static_cast<std::size_t>(options.limits.max_connections)) {
      beast::error_code ec;
      asio::write(s,
                  asio::buffer(wire::refusalBytes(
                      503, "Service Unavailable",
                      fmt::format("at most {} connections are served at once; retry later",
                                  options.limits.max_connections))),
                  ec);
      s.shutdown(Socket::shutdown_both, ec);
      s.close(ec);
      return;
    }
    std::make_shared<Session<Socket>>(std::move(s), router, registry, options, handlers)->start();
  }

  std::chrono::milliseconds tcp_delay{50}, unix_delay{50};
  void acceptTcp() {
    tcp_acceptor->async_accept(asio::make_strand(io), [this](beast::error_code ec, tcp::socket s) {
      if (stopping || ec == asio::error::operation_aborted) return;
      if (ec) return onAcceptError(ec, tcp_backoff, tcp_delay, [this] { acceptTcp(); });
      accepted(tcp_delay);
      s.set_option(tcp::no_delay(true), ec);
      serve(std::move(s));
      acceptTcp();
    });
  }
  void acceptUnix() {
    unix_acceptor->async_accept(
        asio::make_strand(io), [this](beast::error_code ec, unix_stream::socket s) {
          if (stopping || ec == asio::error::operation_aborted) return;
          if (ec) {
            return onAcceptError(ec, unix_backoff, unix_delay, [this] { acceptUnix(); });
          }
          accepted(unix_delay);
          serve(std::move(s));
          acceptUnix();
        });
  }
};

HttpServer::HttpServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
HttpServer::~HttpServer() { stop(); }

namespace {

Expected<tcp::endpoint> parseListen(const std::string& listen) {
  const auto colon = listen.rfind(':');
  if (colon == std::string::npos) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("listen address '{}': expected HOST:PORT", listen));
  }
  std::string host = listen.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  int port = -1;
  try {
    std::size_t used = 0;
    port = std::stoi(listen.substr(colon + 1), &used);
    if (used != listen.size() - colon - 1) port = -1;
  } catch (...) {
    port = -1;
  }
  if (port < 0 || port > 65535) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("listen address '{}': the port must be 0..65535", listen));
  }
  beast::error_code ec;
  const auto address = asio::ip::make_address(host, ec);
  if (ec) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("listen address '{}': '{}' is not an IP address", listen, host));
  }
  return tcp::endpoint(address, static_cast<unsigned short>(port));
}

}  // namespace

Expected<std::unique_ptr<HttpServer>> HttpServer::start(Router& router,
                                                        const ServerOptions& options) {
  auto impl = std::make_unique<Impl>(router, options);
  auto endpoint = parseListen(options.listen);
  if (!endpoint) return std::unexpected(endpoint.error());
  beast::error_code ec;
  tcp::acceptor acceptor(impl->io);
  acceptor.open(endpoint->protocol(), ec);
  if (!ec) acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor.bind(*endpoint, ec);
  if (!ec) acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    return fail(ErrorCode::kUnavailable,
                fmt::format("cannot listen on {}: {}", options.listen, ec.message()));
  }
  impl->port = acceptor.local_endpoint().port();
  impl->tcp_acceptor.emplace(std::move(acceptor));
  if (!options.unix_socket.empty()) {
    std::error_code fs_ec;
    std::filesystem::remove(options.unix_socket, fs_ec);
    unix_stream::acceptor ua(impl->io);
    const unix_stream::endpoint uep(options.unix_socket);
    ua.open(uep.protocol(), ec);
    if (!ec) ua.bind(uep, ec);
    if (!ec) ua.listen(asio::socket_base::max_listen_connections, ec);
    if (ec) {
      return fail(ErrorCode::kUnavailable, fmt::format("cannot listen on unix socket {}: {}",
                                                       options.unix_socket, ec.message()));
    }
    impl->unix_acceptor.emplace(std::move(ua));
    impl->acceptUnix();
  }
  impl->acceptTcp();
  Impl* raw = impl.get();
  router.setListenerProbe([raw] {
    ListenerHealth h;
    {
      std::lock_guard lock(raw->health_mutex);
      h = raw->health;
    }
    h.connections = static_cast<int>(raw->registry.size());
    h.event_streams = raw->registry.streams.load();
    return h;
  });
  const int n = std::max(1, options.io_threads);
  for (int i = 0; i < n; ++i) {
    impl->threads.emplace_back([io = &impl->io] {
      // A handler that throws must not take the listener down with it.
      while (true) {
        try {
          io->run();
          return;
        } catch (const std::exception& e) {
          spdlog::error("HTTP I/O thread: {}; going on", e.what());
        }
      }
    });
  }
  return std::unique_ptr<HttpServer>(new HttpServer(std::move(impl)));
}

int HttpServer::port() const { return impl_->port; }

ListenerHealth HttpServer::health() const {
  std::lock_guard lock(impl_->health_mutex);
  ListenerHealth h = impl_->health;
  h.connections = static_cast<int>(impl_->registry.size());
  h.event_streams = impl_->registry.streams.load();
  return h;
}

void HttpServer::stop() {
  if (!impl_ || impl_->stopped) return;
  impl_->stopped = true;
  impl_->stopping = true;
  asio::post(impl_->io, [impl = impl_.get()] {
    beast::error_code ec;
    if (impl->tcp_acceptor) impl->tcp_acceptor->close(ec);
    if (impl->unix_acceptor) impl->unix_acceptor->close(ec);
    impl->tcp_backoff.cancel();
    impl->unix_backoff.cancel();
  });
  std::vector<std::shared_ptr<Closable>> live;
  {
    std::lock_guard lock(impl_->registry.mutex);
    live.assign(impl_->registry.live.begin(), impl_->registry.live.end());
  }
  for (auto& c : live) c->close();
  impl_->handlers.join();  // requests in the handlers finish; their answers are dropped
  // Give the closes a moment to run, then stop the loop.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  impl_->io.stop();
  for (auto& t : impl_->threads) t.join();
  impl_->threads.clear();
  impl_->router.setListenerProbe(nullptr);
  if (!impl_->options.unix_socket.empty()) {
    std::error_code fs_ec;
    std::filesystem::remove(impl_->options.unix_socket, fs_ec);
  }
}

}  // namespace rfgrasp::api
