#include "drivers/llrp/llrp_connection.hpp"

#include <fmt/format.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <utility>

namespace rfgrasp::drivers::llrp {

namespace {

using SteadyClock = std::chrono::steady_clock;

SteadyClock::time_point after(double seconds) {
  return SteadyClock::now() +
         std::chrono::microseconds(static_cast<long>(std::max(0.0, seconds) * 1e6));
}

int msUntil(SteadyClock::time_point deadline) {
  const auto left =
      std::chrono::duration_cast<std::chrono::milliseconds>(deadline - SteadyClock::now());
  return static_cast<int>(std::clamp<long>(left.count(), 0, 60'000));
}

// Waits for `events` on fd until the deadline: false on timeout.
Expected<bool> waitFor(int fd, short events, SteadyClock::time_point deadline) {
  while (true) {
    pollfd p{fd, events, 0};
    const int n = ::poll(&p, 1, msUntil(deadline));
    if (n > 0) return true;
    if (n == 0 && SteadyClock::now() >= deadline) return false;
    if (n < 0 && errno != EINTR) {
      return fail(ErrorCode::kIo, fmt::format("poll: {}", std::strerror(errno)));
    }
  }
}

}  // namespace

Expected<LlrpConnection> LlrpConnection::open(const std::string& host, int port, double timeout_s) {
  const std::string peer = fmt::format("{}:{}", host, port);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (const int rc = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found);
      rc != 0) {
    return fail(ErrorCode::kUnavailable,
                fmt::format("cannot resolve LLRP reader host '{}': {}", host, ::gai_strerror(rc)));
  }
  const auto deadline = after(timeout_s);
  std::string why = "no address";
  for (addrinfo* a = found; a != nullptr; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) continue;
    int rc = ::connect(fd, a->ai_addr, a->ai_addrlen);
    int err = rc == 0 ? 0 : errno;
    if (rc != 0 && err == EINPROGRESS) {
      auto ready = waitFor(fd, POLLOUT, deadline);
      socklen_t len = sizeof(err);
      if (!ready || !*ready) {
        err = ETIMEDOUT;
      } else if (::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) != 0) {
        err = errno;
      }
    }
    if (err == 0) {
      const int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
      ::freeaddrinfo(found);
      return LlrpConnection(fd, peer);
    }
    why = std::strerror(err);
    ::close(fd);
  }
  ::freeaddrinfo(found);
  return fail(ErrorCode::kUnavailable,
              fmt::format("cannot connect to {}: {} (check the address, that the reader is "
                          "powered and that LLRP is enabled on port {})",
                          peer, why, port));
}

LlrpConnection::~LlrpConnection() { close(); }

LlrpConnection::LlrpConnection(LlrpConnection&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), peer_(std::move(other.peer_)), rx_(std::move(other.rx_)) {}

LlrpConnection& LlrpConnection::operator=(LlrpConnection&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = std::exchange(other.fd_, -1);
    peer_ = std::move(other.peer_);
    rx_ = std::move(other.rx_);
  }
  return *this;
}

void LlrpConnection::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  rx_.clear();
}

Expected<void> LlrpConnection::send(ByteView message, double timeout_s) {
  if (fd_ < 0) return fail(ErrorCode::kUnavailable, "not connected");
  const auto deadline = after(timeout_s);
  std::size_t sent = 0;
  while (sent < message.size()) {
    const ssize_t n =
        ::send(fd_, message.data() + sent, message.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
      auto ready = waitFor(fd_, POLLOUT, deadline);
      if (!ready) return std::unexpected(ready.error());
      if (!*ready) {
        return fail(ErrorCode::kUnavailable, "the reader accepts no data (send timed out)");
      }
      continue;
    }
    return fail(ErrorCode::kUnavailable,
                fmt::format("{}: connection lost while sending: {}", peer_, std::strerror(errno)));
  }
  return {};
}

Expected<std::optional<Message>> LlrpConnection::receive(double timeout_s) {
  if (fd_ < 0) return fail(ErrorCode::kUnavailable, "not connected");
  const auto deadline = after(timeout_s);
  while (true) {
    std::size_t consumed = 0;
    auto taken = takeMessage(rx_, consumed);
    if (!taken) return std::unexpected(taken.error());
    if (*taken) {
      rx_.erase(rx_.begin(), rx_.begin() + static_cast<std::ptrdiff_t>(consumed));
      return taken;
    }
    std::uint8_t chunk[16384];
    const ssize_t n = ::recv(fd_, chunk, sizeof chunk, MSG_DONTWAIT);
    if (n > 0) {
      rx_.insert(rx_.end(), chunk, chunk + n);
      continue;
    }
    if (n == 0) {
      return fail(ErrorCode::kUnavailable, "the reader closed the connection");
    }
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      return fail(ErrorCode::kUnavailable,
                  fmt::format("connection lost: {}", std::strerror(errno)));
    }
    if (SteadyClock::now() >= deadline) return std::optional<Message>{};
    auto ready = waitFor(fd_, POLLIN, deadline);
    if (!ready) return std::unexpected(ready.error());
    if (!*ready) return std::optional<Message>{};
  }
}

}  // namespace rfgrasp::drivers::llrp
