#include "api/http_server.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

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

constexpr int kReplayPage = 1000;

// Connections the server can close on stop().
class Closable {
 public:
  virtual ~Closable() = default;
  virtual void close() = 0;
};

struct Registry {
  mutable std::mutex mutex;
  std::set<std::shared_ptr<Closable>> live;
  std::atomic<int> streams{0};
  std::size_t size() const {
    std::lock_guard lock(mutex);
    return live.size();
  }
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
  return fmt::format("id: {}\nevent: {}\ndata: {}\n\n", e.id, e.type, dumpJson(toJson(e)));
}

// The whole answer for a connection refused at accept (too many open).
std::string refusalBytes(int status, const char* title, const std::string& detail) {
  const std::string body = problemJson(status, title, detail);
  return fmt::format("HTTP/1.1 {} {}\r\nServer: rfgraspd\r\nContent-Type: application/problem+json"
                     "\r\nContent-Length: {}\r\nConnection: close\r\nRetry-After: 1\r\n\r\n{}",
                     status, title, body.size(), body);
}

std::chrono::milliseconds ms(double s) {
  return std::chrono::milliseconds(static_cast<long long>(s * 1000.0));
}

// The refusal for a parse that failed with `ec`, or empty where the connection is only closed
// (the peer went away, or what came is not worth an answer).
std::optional<HttpResponse> refusalFor(const beast::error_code& ec, const ServerOptions& o) {
  if (ec == http::error::body_limit) {
    return problem(413, "Content Too Large",
                   fmt::format("request bodies are limited to {} bytes", o.max_body_bytes));
  }
  if (ec == http::error::header_limit) {
    return problem(431, "Request Header Fields Too Large",
                   fmt::format("the request line and headers are limited to {} bytes",
                               o.max_header_bytes));
  }
  if (ec == http::error::end_of_stream || ec == http::error::partial_message ||
      ec == http::error::need_more || ec == http::error::need_buffer) {
    return std::nullopt;
  }
  if (ec.category() == http::make_error_code(http::error::bad_target).category()) {
    return problem(400, "Bad Request", fmt::format("malformed HTTP request: {}", ec.message()));
  }
  return std::nullopt;
}

HttpRequest toHttpRequest(http::request<http::string_body>& req) {
  HttpRequest r;
  r.method = std::string(req.method_string());
  r.target = std::string(req.target());
  for (const auto& f : req) {
    std::string name(f.name_string());
    for (auto& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    r.headers[name] = std::string(f.value());
  }
  r.body = std::move(req.body());
  return r;
}

void limit(http::request_parser<http::string_body>& parser, const ServerOptions& o) {
  parser.header_limit(static_cast<std::uint32_t>(o.max_header_bytes));
  parser.body_limit(o.max_body_bytes);
}

template <typename Socket>
class Session : public Closable, public std::enable_shared_from_this<Session<Socket>> {
 public:
  Session(Socket socket, Router& router, Registry& registry, const ServerOptions& options,
          asio::thread_pool& handlers)
      : socket_(std::move(socket)),
        strand_(asio::make_strand(socket_.get_executor())),
        heartbeat_(strand_),
        deadline_(strand_),
        router_(router),
        registry_(registry),
        options_(options),
        handlers_(handlers) {}

  void start() {
    registry_.add(this->shared_from_this());
    asio::dispatch(strand_, [self = this->shared_from_this()] { self->readRequest(true); });
  }

  void close() override {
    asio::post(strand_, [self = this->shared_from_this()] { self->shutdown(); });
  }

 private:
  enum class Wait { kNone, kIdle, kHeader, kBody };

  // A deadline for what the connection waits for now; on expiry the socket's operations are
  // canceled and the handler that sees operation_aborted reads `expired_`.
  void arm(Wait what, double seconds) {
    waiting_ = what;
    expired_ = Wait::kNone;
    deadline_.expires_after(ms(seconds));
    deadline_.async_wait([self = this->shared_from_this(), what](beast::error_code ec) {
      if (ec || self->closed_ || self->waiting_ != what) return;
      self->expired_ = what;
      beast::error_code ignored;
      self->socket_.cancel(ignored);
    });
  }
  void disarm() {
    waiting_ = Wait::kNone;
    deadline_.cancel();
  }

  void readRequest(bool first) {
    parser_.emplace();
    limit(*parser_, options_);
    if (buffer_.size() > 0) return readHeader();
    // Nothing buffered: wait for the first byte, then the header clock starts. A connection
    // that sends nothing (a new one within the header timeout, a kept-alive one within the
    // idle timeout) is closed without an answer.
    arm(Wait::kIdle, first ? options_.header_timeout_s : options_.idle_timeout_s);
    socket_.async_wait(Socket::wait_read,
                       asio::bind_executor(strand_, [self = this->shared_from_this()](
                                                        beast::error_code ec) {
                         if (ec) return self->onFailure(ec);
                         self->readHeader();
                       }));
  }

  void readHeader() {
    if (waiting_ != Wait::kHeader) arm(Wait::kHeader, options_.header_timeout_s);
    http::async_read_header(socket_, buffer_, *parser_,
                            asio::bind_executor(strand_, [self = this->shared_from_this()](
                                                             beast::error_code ec, std::size_t) {
                              self->onHeader(ec);
                            }));
  }

  void onHeader(beast::error_code ec) {
    if (ec) return onFailure(ec);
    if (parser_->is_done()) return dispatch();
    arm(Wait::kBody, options_.body_timeout_s);
    http::async_read(socket_, buffer_, *parser_,
                     asio::bind_executor(strand_, [self = this->shared_from_this()](
                                                      beast::error_code e, std::size_t) {
                       if (e) return self->onFailure(e);
                       self->dispatch();
                     }));
  }

  // Every way a read can end without a request: a refusal where one can still be written.
  void onFailure(beast::error_code ec) {
    if (closed_) return;
    const Wait expired = expired_;
    disarm();
    if (expired == Wait::kHeader || expired == Wait::kBody) {
      return refuse(408, "Request Timeout",
                    fmt::format("the request's {} did not arrive within {} s",
                                expired == Wait::kHeader ? "headers" : "body",
                                expired == Wait::kHeader ? options_.header_timeout_s
                                                         : options_.body_timeout_s));
    }
    if (expired == Wait::kIdle) return shutdown();
    if (auto refusal = refusalFor(ec, options_)) return writeResponse(*refusal, false, false);
    shutdown();
  }

  void refuse(int status, const char* title, const std::string& detail) {
    writeResponse(problem(status, title, detail), false, false);
  }

  void dispatch() {
    disarm();
    auto& req = parser_->get();
    const bool keep_alive = req.keep_alive();
    const bool head = req.method() == http::verb::head;
    HttpRequest r = toHttpRequest(req);
    if (r.method == "GET" && splitTarget(r.target).first == "/v1/events") {
      return startEventStream(r);
    }
    if (Router::isEmergencyStop(r)) {
      // Its own path: answered here on the I/O thread, never queued behind the handlers.
      return writeResponse(router_.handle(r), keep_alive, false);
    }
    asio::post(handlers_, [self = this->shared_from_this(), r = std::move(r), keep_alive, head] {
      HttpResponse resp = self->router_.handle(r);
      asio::post(self->strand_, [self, resp = std::move(resp), keep_alive, head] {
        self->writeResponse(resp, keep_alive, head);
      });
    });
  }

  template <typename Body>
  void fill(http::response<Body>& res, const HttpResponse& resp, bool keep_alive) {
    res.set(http::field::server, "rfgraspd");
    res.set(http::field::content_type, resp.content_type);
    for (const auto& [k, v] : resp.headers) res.set(k, v);
    res.keep_alive(keep_alive);
  }

  void writeResponse(const HttpResponse& resp, bool keep_alive, bool head) {
    if (closed_) return;
    auto done = [self = this->shared_from_this(), keep_alive](beast::error_code ec, std::size_t) {
      if (ec || !keep_alive) return self->shutdown();
      self->readRequest(false);
    };
    if (head) {
      // HEAD: the GET's headers, its length included, and no body.
      auto res = std::make_shared<http::response<http::empty_body>>(
          static_cast<http::status>(resp.status), 11);
      fill(*res, resp, keep_alive);
      res->content_length(resp.body.size());
      http::async_write(socket_, *res, asio::bind_executor(strand_, [res, done](auto ec, auto n) {
                          done(ec, n);
                        }));
      return;
    }
    auto res = std::make_shared<http::response<http::string_body>>(
        static_cast<http::status>(resp.status), 11);
    fill(*res, resp, keep_alive);
    res->body() = resp.body;
    res->prepare_payload();
    http::async_write(socket_, *res, asio::bind_executor(strand_, [res, done](auto ec, auto n) {
                        done(ec, n);
                      }));
  }

  // --- server-sent events -------------------------------------------------------------------
  void startEventStream(const HttpRequest& r) {
    if (auto denied = router_.authorizeEvents(r)) return writeResponse(*denied, false, false);
    std::int64_t after = 0;
    if (r.has("last-event-id")) {
      const auto id = parseEventId(r.header("last-event-id"));
      if (!id) {
        return refuse(400, "Bad Request",
                      "Last-Event-ID: expected the id of an event received earlier");
      }
      after = *id;
    }
    if (++registry_.streams > options_.max_event_streams) {
      --registry_.streams;
      return refuse(503, "Service Unavailable",
                    fmt::format("at most {} event streams are served at once; retry later",
                                options_.max_event_streams));
    }
    counted_stream_ = true;
    Service& svc = router_.service();
    // Subscribe before replaying so nothing falls between the two; duplicates are skipped by
    // id, and live events that arrive during a replay are read from the journal instead.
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
    // Older events than this were pruned: a client resuming from before it missed some.
    snapshot["first_event_id"] = svc.firstEventId().value_or(0);
    head += fmt::format("event: snapshot\ndata: {}\n\n", dumpJson(snapshot));
    queue_.push_back(std::move(head));
    if (after > 0) {
      replaying_ = true;
      sent_id_ = after;
      replayPage();
    } else {
      sent_id_ = newest;  // a fresh subscriber starts from now
    }
    flush();
    armHeartbeat();
  }

  // One page of missed events from the journal; the last page (short) ends the replay.
  void replayPage() {
    auto missed = router_.service().eventsAfter(sent_id_, kReplayPage);
    if (!missed) {
      spdlog::error("event replay: {}", missed.error().message);
      return shutdown();
    }
    for (const auto& e : *missed) {
      queue_.push_back(sseFrame(e));
      sent_id_ = e.id;
    }
    if (static_cast<int>(missed->size()) < kReplayPage) replaying_ = false;
  }

  void enqueueEvent(const EventRecord& e) {
    if (!streaming_ || replaying_ || e.id <= sent_id_) return;
    if (queue_.size() >= options_.stream_queue_events) {
      // Too far behind: close; the client resumes from its last id and loses nothing.
      spdlog::warn("event stream {} events behind: closed (the client resumes by Last-Event-ID)",
                   queue_.size());
      return shutdown();
    }
    sent_id_ = e.id;
    queue_.push_back(sseFrame(e));
    flush();
  }

  void flush() {
    if (writing_ || closed_) return;
    if (queue_.empty() && replaying_) replayPage();
    if (queue_.empty()) return;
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
    heartbeat_.expires_after(ms(options_.heartbeat_s));
    heartbeat_.async_wait([self = this->shared_from_this()](beast::error_code ec) {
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
    if (counted_stream_) --registry_.streams;
    heartbeat_.cancel();
    deadline_.cancel();
    beast::error_code ec;
    socket_.shutdown(Socket::shutdown_both, ec);
    socket_.close(ec);
    registry_.remove(this->shared_from_this());
  }

  Socket socket_;
  asio::strand<typename Socket::executor_type> strand_;
  asio::steady_timer heartbeat_;
  asio::steady_timer deadline_;
  Router& router_;
  Registry& registry_;
  const ServerOptions& options_;
  asio::thread_pool& handlers_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::unique_ptr<Subscription> subscription_;
  std::deque<std::string> queue_;
  std::string current_;
  Wait waiting_ = Wait::kNone;
  Wait expired_ = Wait::kNone;
  bool writing_ = false;
  bool streaming_ = false;
  bool replaying_ = false;
  bool counted_stream_ = false;
  bool closed_ = false;
  std::int64_t sent_id_ = 0;
};

}  // namespace

ParsedRequest parseRequest(const std::string& bytes, const ServerOptions& limits) {
  ParsedRequest out;
  http::request_parser<http::string_body> parser;
  limit(parser, limits);
  parser.eager(true);
  beast::error_code ec;
  std::size_t used = 0;
  while (used < bytes.size() && !parser.is_done()) {
    const std::size_t n = parser.put(asio::buffer(bytes.data() + used, bytes.size() - used), ec);
    used += n;
    if (ec == http::error::need_more) {
      ec = {};
      if (n == 0) break;
      continue;
    }
    if (ec) break;
    if (n == 0) break;
  }
  if (!ec && !parser.is_done() && used == bytes.size()) {
    parser.put_eof(ec);  // the bytes end here: a body that ends with the stream is complete
  }
  if (parser.is_done() && !ec) {
    auto& req = parser.get();
    out.head = req.method() == http::verb::head;
    out.keep_alive = req.keep_alive();
    out.request = toHttpRequest(req);
    return out;
  }
  if (ec) out.refusal = refusalFor(ec, limits);
  return out;
}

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
    if (registry.size() >= static_cast<std::size_t>(options.max_connections)) {
      beast::error_code ec;
      asio::write(s, asio::buffer(refusalBytes(
                         503, "Service Unavailable",
                         fmt::format("at most {} connections are served at once; retry later",
                                     options.max_connections))),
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
    unix_acceptor->async_accept(asio::make_strand(io),
                                [this](beast::error_code ec, unix_stream::socket s) {
                                  if (stopping || ec == asio::error::operation_aborted) return;
                                  if (ec) {
                                    return onAcceptError(ec, unix_backoff, unix_delay,
                                                         [this] { acceptUnix(); });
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
      return fail(ErrorCode::kUnavailable,
                  fmt::format("cannot listen on unix socket {}: {}", options.unix_socket,
                              ec.message()));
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
