#include "api/http_wire.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "api/codecs.hpp"

namespace rfgrasp::api {
namespace wire {

std::string sseFrame(const EventRecord& e) {
  return fmt::format("id: {}\nevent: {}\ndata: {}\n\n", e.id, e.type, dumpJson(toJson(e)));
}

std::string refusalBytes(int status, const char* title, const std::string& detail) {
  const std::string body = problemJson(status, title, detail);
  return fmt::format(
      "HTTP/1.1 {} {}\r\nServer: rfgraspd\r\nContent-Type: application/problem+json"
      "\r\nContent-Length: {}\r\nConnection: close\r\nRetry-After: 1\r\n\r\n{}",
      status, title, body.size(), body);
}

std::chrono::milliseconds ms(double s) {
  return std::chrono::milliseconds(static_cast<long long>(s * 1000.0));
}

std::optional<HttpResponse> refusalFor(const beast::error_code& ec, const ServerOptions& o) {
  if (ec == http::error::body_limit) {
    return problem(413, "Content Too Large",
                   fmt::format("request bodies are limited to {} bytes", o.limits.max_body_bytes));
  }
  if (ec == http::error::header_limit) {
    return problem(431, "Request Header Fields Too Large",
                   fmt::format("the request line and headers are limited to {} bytes",
                               o.limits.max_header_bytes));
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
  parser.header_limit(static_cast<std::uint32_t>(o.limits.max_header_bytes));
  parser.body_limit(static_cast<std::uint64_t>(o.limits.max_body_bytes));
}

}  // namespace wire

ParsedRequest parseRequest(const std::string& bytes, const ServerOptions& limits) {
  ParsedRequest out;
  wire::http::request_parser<wire::http::string_body> parser;
  wire::limit(parser, limits);
  parser.eager(true);
  wire::beast::error_code ec;
  std::size_t used = 0;
  while (used < bytes.size() && !parser.is_done()) {
    const std::size_t n =
        parser.put(wire::asio::buffer(bytes.data() + used, bytes.size() - used), ec);
    used += n;
    if (ec == wire::http::error::need_more) {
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
    out.head = req.method() == wire::http::verb::head;
    out.keep_alive = req.keep_alive();
    out.request = wire::toHttpRequest(req);
    return out;
  }
  if (ec) out.refusal = wire::refusalFor(ec, limits);
  return out;
}

}  // namespace rfgrasp::api
