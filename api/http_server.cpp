#include "api/http_server.hpp"

#include <fmt/format.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <deque>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "api/codecs.hpp"

namespace rfgrasp::api {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;
using unix_stream = asio::local::stream_protocol;

namespace {

// Connections the server can close on stop().
class Closable {
 public:
  virtual ~Closable() = default;
  virtual void close() = 0;
};

struct Registry {
  std::mutex mutex;
  std::set<std::shared_ptr<Closable>> live;
  bool stopping = false;
  void add(const std::shared_ptr<Closable>& c) {
    std::lock_guard lock(mutex);
    live.insert(c);
  }
  void remove(const std::shared_ptr<Closable>& c) {
    std::lock_guard lock(mutex);
    live.erase(c);
  }
};

std::string sseFrame(const EventRecord& e) {
  return fmt::format("id: {}\nevent: {}\ndata: {}\n\n", e.id, e.type, toJson(e).dump());
}

template <typename Socket>
class Session : public Closable, public std::enable_shared_from_this<Session<Socket>> {
 public:
  Session(Socket socket, Router& router, Registry& registry, const ServerOptions& options)
      : socket_(std::move(socket)),
        strand_(asio::make_strand(socket_.get_executor())),
        timer_(strand_),
        router_(router),
        registry_(registry),
        options_(options) {}

  void start() {
    registry_.add(this->shared_from_this());
    readRequest();
  }

  void close() override {
    asio::post(strand_, [self = this->shared_from_this()] { self->shutdown(); });
  }

 private:
  void readRequest() {
    parser_.emplace();
    parser_->body_limit(options_.max_body_bytes);
    http::async_read(socket_, buffer_, *parser_,
                     asio::bind_executor(strand_, [self = this->shared_from_this()](
                                                      beast::error_code ec, std::size_t) {
                       self->onRead(ec);
                     }));
  }

  void onRead(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == asio::error::operation_aborted) {
      return shutdown();
    }
    if (ec == http::error::body_limit) {
      return writeResponse(problem(413, "Content Too Large",
                                   fmt::format("request bodies are limited to {} bytes",
                                               options_.max_body_bytes)),
                           false);
    }
    if (ec) return shutdown();
    auto& req = parser_->get();
    HttpRequest r;
    r.method = std::string(req.method_string());
    r.target = std::string(req.target());
    for (const auto& f : req) {
      std::string name(f.name_string());
      for (auto& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      r.headers[name] = std::string(f.value());
    }
    r.body = req.body();
    const bool keep_alive = req.keep_alive();
    if (splitTarget(r.target).first == "/v1/events" && r.method == "GET") {
      return startEventStream(r);
    }
    writeResponse(router_.handle(r), keep_alive);
  }

  void writeResponse(const HttpResponse& resp, bool keep_alive) {
    auto res = std::make_shared<http::response<http::string_body>>(
        static_cast<http::status>(resp.status), 11);
    res->set(http::field::server, "rfgraspd");
    res->set(http::field::content_type, resp.content_type);
    for (const auto& [k, v] : resp.headers) res->set(k, v);
    res->keep_alive(keep_alive);
    res->body() = resp.body;
    res->prepare_payload();
    http::async_write(socket_, *res,
                      asio::bind_executor(strand_, [self = this->shared_from_this(), res,
                                                    keep_alive](beast::error_code ec, std::size_t) {
                        if (ec || !keep_alive) return self->shutdown();
                        self->readRequest();
                      }));
  }

  // --- server-sent events -------------------------------------------------------------------
  void startEventStream(const HttpRequest& r) {
    if (auto denied = router_.authorizeEvents(r)) return writeResponse(*denied, false);
    std::int64_t after = 0;
    if (const std::string last = r.header("last-event-id"); !last.empty()) {
      try {
        after = std::stoll(last);
      } catch (...) {
        return writeResponse(problem(400, "Bad Request",
                                     "Last-Event-ID: expected the id of an event received earlier"),
                             false);
      }
    }
    Service& svc = router_.service();
    // Subscribe before replaying so nothing falls between the two; duplicates are skipped by id.
    std::weak_ptr<Session> weak = this->shared_from_this();
    subscription_ = svc.subscribe([weak](const EventRecord& e) {
      if (auto self = weak.lock()) {
        asio::post(self->strand_, [self, e] { self->enqueueEvent(e); });
      }
    });
    streaming_ = true;
    std::string head =
        "HTTP/1.1 200 OK\r\nServer: rfgraspd\r\nContent-Type: text/event-stream\r\n"
        "Cache-Control: no-cache\r\nConnection: close\r\nX-Accel-Buffering: no\r\n\r\n";
    // The snapshot: the cell and the tasks not yet finished.
    nlohmann::json snapshot;
    if (auto cell = svc.cell()) snapshot["cell"] = toJson(*cell);
    nlohmann::json active = nlohmann::json::array();
    for (auto state : {engine::TaskState::kRunning, engine::TaskState::kQueued}) {
      if (auto ts = svc.tasks(state, 1000)) {
        for (const auto& t : *ts) active.push_back(toJson(t));
      }
    }
    snapshot["tasks"] = active;
    const std::int64_t newest = svc.lastEventId().value_or(0);
    snapshot["last_event_id"] = newest;
    head += fmt::format("event: snapshot\ndata: {}\n\n", snapshot.dump());
    queue_.push_back(std::move(head));
    if (after > 0) {
      if (auto missed = svc.eventsAfter(after)) {
        for (const auto& e : *missed) {
          queue_.push_back(sseFrame(e));
          sent_id_ = e.id;
        }
      }
    } else {
      sent_id_ = newest;  // a fresh subscriber starts from now
    }
    flush();
    armHeartbeat();
  }

  void enqueueEvent(const EventRecord& e) {
    if (!streaming_ || e.id <= sent_id_) return;
    sent_id_ = e.id;
    queue_.push_back(sseFrame(e));
    flush();
  }

  void flush() {
    if (writing_ || queue_.empty() || closed_) return;
    writing_ = true;
    current_ = std::move(queue_.front());
    queue_.pop_front();
    asio::async_write(socket_, asio::buffer(current_),
                      asio::bind_executor(strand_, [self = this->shared_from_this()](
                                                       beast::error_code ec, std::size_t) {
                        self->writing_ = false;
                        if (ec) return self->shutdown();
                        self->flush();
                      }));
  }

  void armHeartbeat() {
    timer_.expires_after(std::chrono::milliseconds(static_cast<int>(options_.heartbeat_s * 1000)));
    timer_.async_wait([self = this->shared_from_this()](beast::error_code ec) {
      if (ec || self->closed_) return;
      self->queue_.push_back(": keep-alive\n\n");
      self->flush();
      self->armHeartbeat();
    });
  }

  void shutdown() {
    if (closed_) return;
    closed_ = true;
    subscription_.reset();
    timer_.cancel();
    beast::error_code ec;
    socket_.shutdown(Socket::shutdown_both, ec);
    socket_.close(ec);
    registry_.remove(this->shared_from_this());
  }

  Socket socket_;
  asio::strand<typename Socket::executor_type> strand_;
  asio::steady_timer timer_;
  Router& router_;
  Registry& registry_;
  const ServerOptions& options_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::unique_ptr<Subscription> subscription_;
  std::deque<std::string> queue_;
  std::string current_;
  bool writing_ = false;
  bool streaming_ = false;
  bool closed_ = false;
  std::int64_t sent_id_ = 0;
};

}  // namespace

struct HttpServer::Impl {
  asio::io_context io;
  Router& router;
  ServerOptions options;
  Registry registry;
  std::optional<tcp::acceptor> tcp_acceptor;
  std::optional<unix_stream::acceptor> unix_acceptor;
  std::vector<std::thread> threads;
  int port = 0;
  bool stopped = false;

  Impl(Router& r, ServerOptions o) : router(r), options(std::move(o)) {}

  void acceptTcp() {
    tcp_acceptor->async_accept(asio::make_strand(io), [this](beast::error_code ec, tcp::socket s) {
      if (ec) return;  // closed on stop
      s.set_option(tcp::no_delay(true), ec);
      std::make_shared<Session<tcp::socket>>(std::move(s), router, registry, options)->start();
      acceptTcp();
    });
  }
  void acceptUnix() {
    unix_acceptor->async_accept(asio::make_strand(io),
                                [this](beast::error_code ec, unix_stream::socket s) {
                                  if (ec) return;
                                  std::make_shared<Session<unix_stream::socket>>(
                                      std::move(s), router, registry, options)
                                      ->start();
                                  acceptUnix();
                                });
  }
};

HttpServer::HttpServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
HttpServer::~HttpServer() { stop(); }

Expected<std::unique_ptr<HttpServer>> HttpServer::start(Router& router,
                                                        const ServerOptions& options) {
  auto impl = std::make_unique<Impl>(router, options);
  const auto colon = options.listen.rfind(':');
  if (colon == std::string::npos) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("listen address '{}': expected HOST:PORT", options.listen));
  }
  std::string host = options.listen.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  int port = 0;
  try {
    port = std::stoi(options.listen.substr(colon + 1));
  } catch (...) {
    port = -1;
  }
  if (port < 0 || port > 65535) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("listen address '{}': the port must be 0..65535", options.listen));
  }
  beast::error_code ec;
  const auto address = asio::ip::make_address(host, ec);
  if (ec) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("listen address '{}': '{}' is not an IP address", options.listen, host));
  }
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(port));
  tcp::acceptor acceptor(impl->io);
  acceptor.open(endpoint.protocol(), ec);
  if (!ec) acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor.bind(endpoint, ec);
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
      return fail(ErrorCode::kUnavailable,
                  fmt::format("cannot listen on unix socket {}: {}", options.unix_socket,
                              ec.message()));
    }
    impl->unix_acceptor.emplace(std::move(ua));
    impl->acceptUnix();
  }
  impl->acceptTcp();
  const int n = std::max(1, options.threads);
  for (int i = 0; i < n; ++i) {
    impl->threads.emplace_back([io = &impl->io] { io->run(); });
  }
  return std::unique_ptr<HttpServer>(new HttpServer(std::move(impl)));
}

int HttpServer::port() const { return impl_->port; }

void HttpServer::stop() {
  if (!impl_ || impl_->stopped) return;
  impl_->stopped = true;
  asio::post(impl_->io, [impl = impl_.get()] {
    beast::error_code ec;
    if (impl->tcp_acceptor) impl->tcp_acceptor->close(ec);
    if (impl->unix_acceptor) impl->unix_acceptor->close(ec);
  });
  std::vector<std::shared_ptr<Closable>> live;
  {
    std::lock_guard lock(impl_->registry.mutex);
    live.assign(impl_->registry.live.begin(), impl_->registry.live.end());
  }
  for (auto& c : live) c->close();
  // Give the closes a moment to run, then stop the loop.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  impl_->io.stop();
  for (auto& t : impl_->threads) t.join();
  impl_->threads.clear();
  if (!impl_->options.unix_socket.empty()) {
    std::error_code fs_ec;
    std::filesystem::remove(impl_->options.unix_socket, fs_ec);
  }
}

}  // namespace rfgrasp::api
