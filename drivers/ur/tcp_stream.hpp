#pragma once
// A blocking TCP connection with deadlines on every call, for the UR controller's interfaces
// (RTDE, dashboard, secondary). POSIX sockets: one connection per interface, read by one thread.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "core/common/error.hpp"

namespace rfgrasp::drivers::ur {

class TcpStream {
 public:
  /// Connects within `timeout_s`; the error names the host, the port and the OS's reason.
  static Expected<TcpStream> connect(const std::string& host, int port, double timeout_s);
  TcpStream() = default;
  ~TcpStream();
  TcpStream(TcpStream&& other) noexcept;
  TcpStream& operator=(TcpStream&& other) noexcept;
  TcpStream(const TcpStream&) = delete;
  TcpStream& operator=(const TcpStream&) = delete;

  /// Writes every byte or fails (peer gone, or not writable within `timeout_s`).
  Expected<void> writeAll(std::span<const std::uint8_t> bytes, double timeout_s);
  Expected<void> writeAll(const std::string& text, double timeout_s);
  /// Reads what is there, at least one byte; kUnavailable on timeout, kIo when the peer closed.
  Expected<std::size_t> readSome(std::span<std::uint8_t> buffer, double timeout_s);
  /// Ends the connection both ways; a read blocked in another thread returns.
  void shutdown();
  [[nodiscard]] bool open() const { return fd_ >= 0; }
  [[nodiscard]] const std::string& peer() const { return peer_; }

 private:
  TcpStream(int fd, std::string peer) : fd_(fd), peer_(std::move(peer)) {}
  int fd_ = -1;
  std::string peer_;  ///< host:port, for messages
};

}  // namespace rfgrasp::drivers::ur
