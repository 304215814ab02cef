#pragma once
// The HTTP server's private parts (Beast inside): the registry of open connections, how a
// failed parse is answered, and the conversion of Beast's request to the routes' HttpRequest.
// Included by the server's .cpp files only.

// clang-format off
#include <utility>  // before Boost.Asio, whose awaitable.hpp uses std::exchange
// clang-format on

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>

#include "api/http_server.hpp"

namespace rfgrasp::api::wire {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;

inline constexpr int kReplayPage = 1000;  ///< events read from the journal per replay page

/// A connection the server can close on stop().
class Closable {
 public:
  virtual ~Closable() = default;
  virtual void close() = 0;
};

/// The open connections and, among them, the event streams.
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

/// One server-sent event frame.
std::string sseFrame(const EventRecord& e);
/// The whole answer for a connection refused at accept (too many open).
std::string refusalBytes(int status, const char* title, const std::string& detail);
std::chrono::milliseconds ms(double s);
/// The refusal for a parse that failed with `ec`, or empty where the connection is only closed
/// (the peer went away, or what came is not worth an answer).
std::optional<HttpResponse> refusalFor(const beast::error_code& ec, const ServerOptions& o);
HttpRequest toHttpRequest(http::request<http::string_body>& req);
/// The server's header and body limits on a parser.
void limit(http::request_parser<http::string_body>& parser, const ServerOptions& o);

}  // namespace rfgrasp::api::wire
