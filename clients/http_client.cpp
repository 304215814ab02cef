#include "clients/http_client.hpp"

#include <fmt/format.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>

namespace rfgrasp::client {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

Expected<Endpoint> parseUrl(const std::string& url) {
  constexpr std::string_view kScheme = "http://";
  if (url.rfind(kScheme, 0) != 0) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("url '{}': expected http://HOST:PORT", url));
  }
  std::string rest = url.substr(kScheme.size());
  if (const auto slash = rest.find('/'); slash != std::string::npos) rest = rest.substr(0, slash);
  Endpoint ep;
  const auto colon = rest.rfind(':');
  ep.host = colon == std::string::npos ? rest : rest.substr(0, colon);
  if (colon != std::string::npos) {
    try {
      ep.port = std::stoi(rest.substr(colon + 1));
    } catch (...) {
      return fail(ErrorCode::kInvalidArgument, fmt::format("url '{}': bad port", url));
    }
  }
  return ep;
}

namespace {

Expected<beast::tcp_stream> connect(asio::io_context& io, const Endpoint& ep) {
  beast::tcp_stream stream(io);
  tcp::resolver resolver(io);
  beast::error_code ec;
  auto results = resolver.resolve(ep.host, std::to_string(ep.port), ec);
  if (ec)
    return fail(ErrorCode::kUnavailable,
                fmt::format("cannot resolve {}: {}", ep.host, ec.message()));
  stream.expires_after(std::chrono::milliseconds(static_cast<int>(ep.timeout_s * 1000)));
  stream.connect(results, ec);
  if (ec) {
    return fail(ErrorCode::kUnavailable,
                fmt::format("cannot connect to {}:{}: {} (is rfgraspd running?)", ep.host, ep.port,
                            ec.message()));
  }
  return stream;
}

}  // namespace

Expected<Response> request(const Endpoint& ep, const std::string& method, const std::string& target,
                           const std::string& body,
                           const std::map<std::string, std::string>& headers) {
  asio::io_context io;
  auto stream = connect(io, ep);
  if (!stream) return std::unexpected(stream.error());
  http::request<http::string_body> req(http::string_to_verb(method), target, 11);
  req.set(http::field::host, ep.host);
  req.set(http::field::user_agent, "rfgraspctl");
  if (!ep.token.empty()) req.set(http::field::authorization, "Bearer " + ep.token);
  if (!body.empty()) req.set(http::field::content_type, "application/json");
  for (const auto& [k, v] : headers) req.set(k, v);
  req.body() = body;
  req.prepare_payload();
  beast::error_code ec;
  http::write(*stream, req, ec);
  if (ec) return fail(ErrorCode::kUnavailable, "sending the request failed: " + ec.message());
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(*stream, buffer, res, ec);
  if (ec) return fail(ErrorCode::kUnavailable, "reading the response failed: " + ec.message());
  Response out;
  out.status = static_cast<int>(res.result_int());
  for (const auto& f : res) {
    std::string name(f.name_string());
    for (auto& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    out.headers[name] = std::string(f.value());
  }
  out.body = res.body();
  stream->socket().shutdown(tcp::socket::shutdown_both, ec);
  return out;
}

Expected<void> readEvents(const Endpoint& ep, long long last_event_id,
                          const std::function<bool(const Event&)>& on_event) {
  asio::io_context io;
  auto stream = connect(io, ep);
  if (!stream) return std::unexpected(stream.error());
  std::string head =
      fmt::format("GET /v1/events HTTP/1.1\r\nHost: {}\r\nAccept: text/event-stream\r\n", ep.host);
  if (!ep.token.empty()) head += "Authorization: Bearer " + ep.token + "\r\n";
  if (last_event_id > 0) head += fmt::format("Last-Event-ID: {}\r\n", last_event_id);
  head += "\r\n";
  beast::error_code ec;
  asio::write(*stream, asio::buffer(head), ec);
  if (ec) return fail(ErrorCode::kUnavailable, "sending the request failed: " + ec.message());
  std::string pending;
  bool headers_done = false;
  Event current;
  char buf[4096];
  while (true) {
    const std::size_t n = stream->read_some(asio::buffer(buf), ec);
    if (ec) {
      if (ec == asio::error::eof || ec == beast::error::timeout) return {};
      return fail(ErrorCode::kUnavailable, "event stream broke: " + ec.message());
    }
    pending.append(buf, n);
    if (!headers_done) {
      const auto end = pending.find("\r\n\r\n");
      if (end == std::string::npos) continue;
      const std::string status_line = pending.substr(0, pending.find("\r\n"));
      if (status_line.find(" 200 ") == std::string::npos) {
        return fail(ErrorCode::kFailedPrecondition, "event stream refused: " + status_line);
      }
      pending.erase(0, end + 4);
      headers_done = true;
    }
    std::size_t nl;
    while ((nl = pending.find('\n')) != std::string::npos) {
      const std::string line = pending.substr(0, nl);
      pending.erase(0, nl + 1);
      if (line.empty()) {
        if (!current.type.empty() || !current.data.empty()) {
          if (!on_event(current)) return {};
        }
        current = Event{};
      } else if (line.rfind("id: ", 0) == 0) {
        current.id = line.substr(4);
      } else if (line.rfind("event: ", 0) == 0) {
        current.type = line.substr(7);
      } else if (line.rfind("data: ", 0) == 0) {
        current.data += line.substr(6);
      }
    }
  }
}

}  // namespace rfgrasp::client
