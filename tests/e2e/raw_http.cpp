#include "tests/e2e/raw_http.hpp"

// clang-format off
#include <utility>  // before Boost.Asio, whose awaitable.hpp uses std::exchange
// clang-format on

#include <boost/asio.hpp>
#include <boost/beast.hpp>
#include <chrono>

namespace rfgrasp::e2e {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;

RawReply rawExchange(int port, const std::string& bytes, double timeout_s, bool head) {
  RawReply out;
  asio::io_context io;
  beast::tcp_stream stream(io);
  const auto budget = std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000));
  stream.expires_after(budget);
  beast::error_code ec;
  stream.connect({asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)}, ec);
  if (ec) return out;
  stream.expires_after(budget);
  asio::write(stream, asio::buffer(bytes), ec);
  // A server may answer and close before reading everything sent: read on regardless.
  const auto t0 = std::chrono::steady_clock::now();
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(64 << 20);
  parser.skip(head);
  // Asynchronously: tcp_stream's deadline bounds only asynchronous operations (an event stream
  // never ends by itself).
  stream.expires_after(budget);
  http::async_read(stream, buffer, parser, [&ec](beast::error_code e, std::size_t) { ec = e; });
  io.restart();
  io.run();
  out.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (ec && !parser.is_header_done()) return out;
  out.answered = true;
  const auto& res = parser.get();
  out.status = static_cast<int>(res.result_int());
  for (const auto& f : res) {
    std::string name(f.name_string());
    for (auto& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    out.headers[name] = std::string(f.value());
  }
  out.body = res.body();
  return out;
}

std::string rawRequest(const std::string& method, const std::string& target,
                       const std::string& body, const std::map<std::string, std::string>& headers) {
  std::string r = method + " " + target + " HTTP/1.1\r\n";
  std::map<std::string, std::string> h = {{"Host", "127.0.0.1"}, {"Connection", "close"}};
  if (!body.empty()) {
    h["Content-Type"] = "application/json";
    h["Content-Length"] = std::to_string(body.size());
  }
  for (const auto& [k, v] : headers) h[k] = v;
  for (const auto& [k, v] : h) {
    if (!v.empty() || k != "Host") r += k + ": " + v + "\r\n";
  }
  return r + "\r\n" + body;
}

}  // namespace rfgrasp::e2e
