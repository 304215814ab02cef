#include "drivers/ur/tcp_stream.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <utility>

namespace rfgrasp::drivers::ur {

namespace {

using Clock = std::chrono::steady_clock;

int msUntil(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
  return static_cast<int>(std::max<long>(0, left.count()));
}

Clock::time_point after(double seconds) {
  return Clock::now() + std::chrono::microseconds(static_cast<long>(seconds * 1e6));
}

// Waits until fd is ready for `events`; false on timeout.
Expected<bool> waitFor(int fd, short events, Clock::time_point deadline) {
  while (true) {
    pollfd p{fd, events, 0};
    const int n = ::poll(&p, 1, msUntil(deadline));
    if (n > 0) return true;
    if (n == 0) return false;
    if (errno != EINTR) return fail(ErrorCode::kIo, fmt::format("poll: {}", std::strerror(errno)));
  }
}

}  // namespace

Expected<TcpStream> TcpStream::connect(const std::string& host, int port, double timeout_s) {
  const std::string peer = fmt::format("{}:{}", host, port);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (const int rc = ::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found);
      rc != 0) {
    return fail(ErrorCode::kUnavailable,
                fmt::format("cannot resolve '{}': {}", host, ::gai_strerror(rc)));
  }
  const auto deadline = after(timeout_s);
  std::string why = "no address";
  for (addrinfo* a = found; a != nullptr; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) continue;
    int rc = ::connect(fd, a->ai_addr, a->ai_addrlen);
    if (rc != 0 && errno == EINPROGRESS) {
      auto ready = waitFor(fd, POLLOUT, deadline);
      int err = 0;
      socklen_t len = sizeof(err);
      if (ready && *ready && ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) == 0) {
        rc = err == 0 ? 0 : -1;
        errno = err;
      } else {
        rc = -1;
        errno = ready && !*ready ? ETIMEDOUT : errno;
      }
    }
    if (rc == 0) {
      const int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
      ::freeaddrinfo(found);
      return TcpStream(fd, peer);
    }
    why = std::strerror(errno);
    ::close(fd);
  }
  ::freeaddrinfo(found);
  return fail(ErrorCode::kUnavailable, fmt::format("cannot connect to {}: {}", peer, why));
}

TcpStream::~TcpStream() {
  if (fd_ >= 0) ::close(fd_);
}

TcpStream::TcpStream(TcpStream&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), peer_(std::move(other.peer_)) {}

TcpStream& TcpStream::operator=(TcpStream&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    peer_ = std::move(other.peer_);
  }
  return *this;
}

Expected<void> TcpStream::writeAll(std::span<const std::uint8_t> bytes, double timeout_s) {
  if (fd_ < 0) return fail(ErrorCode::kFailedPrecondition, "not connected");
  const auto deadline = after(timeout_s);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      auto ready = waitFor(fd_, POLLOUT, deadline);
      if (!ready) return std::unexpected(ready.error());
      if (!*ready) {
        return fail(ErrorCode::kUnavailable,
                    fmt::format("{} took no data for {:.3g} s", peer_, timeout_s));
      }
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    return fail(ErrorCode::kIo, fmt::format("sending to {}: {}", peer_, std::strerror(errno)));
  }
  return {};
}

Expected<void> TcpStream::writeAll(const std::string& text, double timeout_s) {
  return writeAll(std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()),
                  timeout_s);
}

Expected<std::size_t> TcpStream::readSome(std::span<std::uint8_t> buffer, double timeout_s) {
  if (fd_ < 0) return fail(ErrorCode::kFailedPrecondition, "not connected");
  const auto deadline = after(timeout_s);
  while (true) {
    const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), 0);
    if (n > 0) return static_cast<std::size_t>(n);
    if (n == 0) return fail(ErrorCode::kIo, fmt::format("{} closed the connection", peer_));
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      return fail(ErrorCode::kIo, fmt::format("reading from {}: {}", peer_, std::strerror(errno)));
    }
    auto ready = waitFor(fd_, POLLIN, deadline);
    if (!ready) return std::unexpected(ready.error());
    if (!*ready) {
      return fail(ErrorCode::kUnavailable,
                  fmt::format("{} sent nothing for {:.3g} s", peer_, timeout_s));
    }
  }
}

void TcpStream::shutdown() {
  if (fd_ >= 0) ::shutdown(fd_, SHUT_RDWR);
}

}  // namespace rfgrasp::drivers::ur
