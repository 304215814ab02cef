#pragma once
// Bytes on a socket, for the tests that send what no well-behaved client would: the request as
// given, then the daemon's answer as Beast parses it (or that the connection closed without
// one), each bounded in time.

#include <map>
#include <string>

namespace rfgrasp::e2e {

struct RawReply {
  bool answered = false;  ///< false: the connection closed (or timed out) with no response
  int status = 0;
  std::map<std::string, std::string> headers;  ///< lower-case names
  std::string body;
  double elapsed_s = 0.0;  ///< from the last byte sent to the answer (or the close)
};

/// Connects to 127.0.0.1:port, sends `bytes`, reads one response. `head`: the request was a
/// HEAD (the response has no body whatever its Content-Length).
RawReply rawExchange(int port, const std::string& bytes, double timeout_s = 5.0, bool head = false);

/// A request in HTTP/1.1 with Host and Connection: close, and Content-Type/Length for a body.
std::string rawRequest(const std::string& method, const std::string& target,
                       const std::string& body = "",
                       const std::map<std::string, std::string>& headers = {});

}  // namespace rfgrasp::e2e
