#pragma once
// One HTTP connection of the server (Beast inside; included by http_server.cpp only): reads a
// request within its timeouts, answers it (the e-stop on the I/O thread, every other request on
// the handler pool), or turns into a server-sent event stream.

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <deque>
#include <nlohmann/json.hpp>
#include <optional>

#include "api/codecs.hpp"
#include "api/http_wire.hpp"

namespace rfgrasp::api::wire {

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
    arm(Wait::kIdle, first ? options_.limits.header_timeout_s : options_.limits.idle_timeout_s);
    socket_.async_wait(
        Socket::wait_read,
        asio::bind_executor(strand_, [self = this->shared_from_this()](beast::error_code ec) {
          if (ec) return self->onFailure(ec);
          self->readHeader();
        }));
  }

  void readHeader() {
    arm(Wait::kHeader, options_.limits.header_timeout_s);
    http::async_read_header(socket_, buffer_, *parser_,
                            asio::bind_executor(strand_, [self = this->shared_from_this()](
                                                             beast::error_code ec, std::size_t) {
                              self->onHeader(ec);
                            }));
  }

  void onHeader(beast::error_code ec) {
    if (ec) return onFailure(ec);
    if (parser_->is_done()) return dispatch();
    arm(Wait::kBody, options_.limits.body_timeout_s);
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
                                expired == Wait::kHeader ? options_.limits.header_timeout_s
                                                         : options_.limits.body_timeout_s));
    }
    if (expired == Wait::kIdle) return shutdown();
    if (auto refusal = refusalFor(ec, options_)) return writeResponse(*refusal, false, false);
    shutdown();
  }

  void refuse(int status, const char* title, const std::string& detail,
              const char* retry_after_s = nullptr) {
    HttpResponse r = problem(status, title, detail);
    if (retry_after_s) r.headers["Retry-After"] = retry_after_s;
    writeResponse(r, false, false);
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
    if (!resp.content_type.empty()) res.set(http::field::content_type, resp.content_type);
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
      if (resp.status != 304) res->content_length(resp.body.size());
      http::async_write(socket_, *res, asio::bind_executor(strand_, [res, done](auto ec, auto n) {
                          done(ec, n);
                        }));
      return;
    }
    auto res = std::make_shared<http::response<http::string_body>>(
        static_cast<http::status>(resp.status), 11);
    fill(*res, resp, keep_alive);
    res->body() = resp.body;
    // A 304 has no body and no length of its own (RFC 9110 15.4.5).
    if (resp.status != 304) res->prepare_payload();
    http::async_write(socket_, *res,
                      asio::bind_executor(strand_, [res, done](auto ec, auto n) { done(ec, n); }));
  }

  // --- server-sent events -------------------------------------------------------------------
  void startEventStream(const HttpRequest& r) {
    if (auto denied = router_.authorizeEvents(r)) return writeResponse(*denied, false, false);
    std::optional<std::int64_t> after;  // set: replay what came after it (0: every event kept)
    if (r.has("last-event-id")) {
      const auto id = parseEventId(r.header("last-event-id"));
      if (!id) {
        return refuse(400, "Bad Request",
                      "Last-Event-ID: expected the id of an event received earlier");
      }
      after = *id;
    }
    if (++registry_.streams > options_.limits.max_event_subscribers) {
      --registry_.streams;
      return refuse(503, "Service Unavailable",
                    fmt::format("at most {} event streams are served at once; retry later",
                                options_.limits.max_event_subscribers),
                    "1");
    }
    streaming_ = true;  // counted in registry_.streams until shutdown()
    Service& svc = router_.service();
    // Subscribe before replaying so nothing falls between the two; duplicates are skipped by
    // id, and live events that arrive during a replay are read from the journal instead.
    std::weak_ptr<Session> weak = this->shared_from_this();
    subscription_ = svc.subscribe([weak](const EventRecord& e) {
      if (auto self = weak.lock()) {
        asio::post(self->strand_, [self, e] { self->enqueueEvent(e); });
      }
    });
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
    if (after) {
      replaying_ = true;
      sent_id_ = *after;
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
    if (queue_.size() >= static_cast<std::size_t>(options_.limits.subscriber_queue_events)) {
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
    if (streaming_) --registry_.streams;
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
  bool closed_ = false;
  std::int64_t sent_id_ = 0;
};

}  // namespace rfgrasp::api::wire
