#pragma once
// One TCP connection to an LLRP reader, framed into messages. POSIX sockets, blocking calls with
// deadlines; used by one thread at a time (the reader's cycle lock).

#include <optional>
#include <string>

#include "core/common/error.hpp"
#include "drivers/llrp/llrp_codec.hpp"

namespace rfgrasp::drivers::llrp {

class LlrpConnection {
 public:
  /// Connects within `timeout_s`; kUnavailable naming host:port and the OS's reason. Errors of
  /// the other calls do not repeat the peer (the reader's errors name it).
  static Expected<LlrpConnection> open(const std::string& host, int port, double timeout_s);
  LlrpConnection() = default;
  ~LlrpConnection();
  LlrpConnection(LlrpConnection&& other) noexcept;
  LlrpConnection& operator=(LlrpConnection&& other) noexcept;
  LlrpConnection(const LlrpConnection&) = delete;
  LlrpConnection& operator=(const LlrpConnection&) = delete;

  /// Writes a whole message; kUnavailable when the peer is gone or stalls past `timeout_s`.
  Expected<void> send(ByteView message, double timeout_s);
  /// The next whole message, waiting at most `timeout_s` (0: only what has arrived):
  /// std::nullopt on timeout, kUnavailable when the peer closed or the socket failed, kParse
  /// when the byte stream cannot be framed (the connection is then useless).
  Expected<std::optional<Message>> receive(double timeout_s);
  /// Closes the socket (idempotent).
  void close();
  [[nodiscard]] bool isOpen() const { return fd_ >= 0; }
  [[nodiscard]] const std::string& peer() const { return peer_; }

 private:
  LlrpConnection(int fd, std::string peer) : fd_(fd), peer_(std::move(peer)) {}
  int fd_ = -1;
  std::string peer_;  ///< host:port, for messages
  Bytes rx_;          ///< received bytes not yet framed
};

}  // namespace rfgrasp::drivers::llrp
