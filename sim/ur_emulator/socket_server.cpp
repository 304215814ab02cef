#include "sim/ur_emulator/socket_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace rfgrasp::sim {
namespace {

constexpr std::size_t kMaxInput = 1 << 20;  // a client sending more without a frame is cut off

Expected<int> listenOn(const std::string& name, const std::string& host, int port) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* res = nullptr;
  const std::string service = std::to_string(port);
  if (int rc = ::getaddrinfo(host.c_str(), service.c_str(), &hints, &res); rc != 0) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("{}: cannot resolve host '{}': {}", name, host, ::gai_strerror(rc)));
  }
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) {
    ::freeaddrinfo(res);
    return fail(ErrorCode::kIo, fmt::format("{}: socket(): {}", name, std::strerror(errno)));
  }
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  const int bound = ::bind(fd, res->ai_addr, res->ai_addrlen);
  ::freeaddrinfo(res);
  if (bound != 0 || ::listen(fd, 16) != 0) {
    const int err = errno;
    ::close(fd);
    return fail(ErrorCode::kUnavailable,
                fmt::format("{}: cannot listen on {}:{}: {} (choose another port, or 0 for any)",
                            name, host, port, std::strerror(err)));
  }
  return fd;
}

int boundPort(int fd) {
  sockaddr_in addr{};
  socklen_t len = sizeof addr;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return -1;
  return ntohs(addr.sin_port);
}

}  // namespace

Expected<std::unique_ptr<SocketServer>> SocketServer::create(const std::string& name,
                                                             const std::string& host,
                                                             const std::vector<int>& ports) {
  std::vector<int> fds;
  for (int port : ports) {
    if (port < 0 || port > 65535) {
      for (int fd : fds) ::close(fd);
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("{}: port {} is outside [0, 65535]", name, port));
    }
    auto fd = listenOn(name, host, port);
    if (!fd) {
      for (int f : fds) ::close(f);
      return std::unexpected(fd.error());
    }
    fds.push_back(*fd);
  }
  return std::unique_ptr<SocketServer>(new SocketServer(name, std::move(fds)));
}

SocketServer::SocketServer(std::string name, std::vector<int> listen_fds)
    : name_(std::move(name)), listen_fds_(std::move(listen_fds)) {
  for (int fd : listen_fds_) ports_.push_back(boundPort(fd));
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
}

SocketServer::~SocketServer() {
  stop();
  for (int fd : listen_fds_) ::close(fd);
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

void SocketServer::start(Handlers handlers) {
  handlers_ = std::move(handlers);
  thread_ = std::thread([this] { threadMain(); });
}

void SocketServer::stop() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake();
  if (thread_.joinable()) thread_.join();
  std::lock_guard lock(mutex_);
  for (auto& [id, c] : conns_) ::close(c.fd);
  conns_.clear();
}

int SocketServer::port(std::size_t listener) const {
  return listener < ports_.size() ? ports_[listener] : -1;
}

void SocketServer::wake() {
  const std::uint64_t one = 1;
  if (wake_fd_ >= 0) (void)!::write(wake_fd_, &one, sizeof one);
}

bool SocketServer::send(int conn, std::string bytes) {
  {
    std::lock_guard lock(mutex_);
    auto it = conns_.find(conn);
    if (it == conns_.end() || it->second.dead) return false;
    it->second.pending += bytes.size();
    it->second.out.push_back({std::move(bytes), 0});
  }
  wake();
  return true;
}

void SocketServer::sendAt(int conn, std::string bytes, double due_s) {
  std::lock_guard lock(mutex_);
  held_.push_back({conn, due_s, std::move(bytes)});
}

void SocketServer::releaseDue(double now_s) {
  std::vector<Held> due;
  {
    std::lock_guard lock(mutex_);
    for (auto it = held_.begin(); it != held_.end();) {
      if (it->due_s <= now_s + 1e-9) {
        due.push_back(std::move(*it));
        it = held_.erase(it);
      } else {
        ++it;
      }
    }
  }
  for (Held& h : due) send(h.conn, std::move(h.bytes));
}

bool SocketServer::sendIfRoom(int conn, std::string bytes, std::size_t max_pending) {
  {
    std::lock_guard lock(mutex_);
    auto it = conns_.find(conn);
    if (it == conns_.end() || it->second.dead || it->second.pending > max_pending) return false;
  }
  return send(conn, std::move(bytes));
}

void SocketServer::closeAfterFlush(int conn) {
  {
    std::lock_guard lock(mutex_);
    if (auto it = conns_.find(conn); it != conns_.end()) it->second.close_after_flush = true;
  }
  wake();
}

void SocketServer::closeAll() {
  {
    std::lock_guard lock(mutex_);
    for (auto& [id, c] : conns_) c.dead = true;
  }
  wake();
}

std::vector<int> SocketServer::connections() const {
  std::lock_guard lock(mutex_);
  std::vector<int> ids;
  for (const auto& [id, c] : conns_) {
    if (!c.dead) ids.push_back(id);
  }
  return ids;
}

void SocketServer::threadMain() {
  std::vector<pollfd> fds;
  std::vector<int> ids;
  while (true) {
    fds.clear();
    ids.clear();
    {
      std::lock_guard lock(mutex_);
      if (stop_) return;
      fds.push_back({wake_fd_, POLLIN, 0});
      for (int fd : listen_fds_) fds.push_back({fd, POLLIN, 0});
      for (const auto& [id, c] : conns_) {
        fds.push_back({c.fd, static_cast<short>(c.out.empty() ? POLLIN : POLLIN | POLLOUT), 0});
        ids.push_back(id);
      }
    }
    ::poll(fds.data(), fds.size(), 200);
    if (fds[0].revents & POLLIN) {
      std::uint64_t v = 0;
      (void)!::read(wake_fd_, &v, sizeof v);
    }
    for (std::size_t l = 0; l < listen_fds_.size(); ++l) {
      if (fds[1 + l].revents & POLLIN) acceptAll(l);
    }
    const std::size_t base = 1 + listen_fds_.size();
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if ((fds[base + i].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      std::string* buffer = nullptr;
      {
        std::lock_guard lock(mutex_);
        auto it = conns_.find(ids[i]);
        if (it == conns_.end() || it->second.dead) continue;
        buffer = &it->second.in;  // touched by this thread only; the node stays while we run
      }
      // Bytes that arrived just before a close are still handled.
      if (readFrom(ids[i], *buffer) && handlers_.on_data) handlers_.on_data(ids[i], *buffer);
    }
    flush();
    for (int id : reap()) {
      if (handlers_.on_disconnect) handlers_.on_disconnect(id);
    }
  }
}

void SocketServer::acceptAll(std::size_t listener) {
  while (true) {
    const int fd = ::accept4(listen_fds_[listener], nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return;
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    int id = 0;
    {
      std::lock_guard lock(mutex_);
      id = next_id_++;
      Connection c;
      c.fd = fd;
      c.listener = listener;
      conns_.emplace(id, std::move(c));
    }
    if (handlers_.on_connect) handlers_.on_connect(id, listener);
  }
}

bool SocketServer::readFrom(int conn, std::string& buffer) {
  int fd = -1;
  {
    std::lock_guard lock(mutex_);
    fd = conns_.at(conn).fd;
  }
  char chunk[8192];
  bool got = false;
  while (true) {
    const ssize_t n = ::recv(fd, chunk, sizeof chunk, MSG_DONTWAIT);
    if (n > 0) {
      buffer.append(chunk, static_cast<std::size_t>(n));
      got = true;
      if (buffer.size() > kMaxInput) break;
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return got;
    if (n < 0 && errno == EINTR) continue;
    break;  // closed by the peer, or failed
  }
  std::lock_guard lock(mutex_);
  conns_.at(conn).dead = true;
  return got && buffer.size() <= kMaxInput;
}

void SocketServer::flush() {
  std::lock_guard lock(mutex_);
  for (auto& [id, c] : conns_) {
    while (!c.dead && !c.out.empty()) {
      Chunk& chunk = c.out.front();
      const ssize_t n = ::send(c.fd, chunk.bytes.data() + chunk.offset,
                               chunk.bytes.size() - chunk.offset, MSG_DONTWAIT | MSG_NOSIGNAL);
      if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) c.dead = true;
        break;
      }
      chunk.offset += static_cast<std::size_t>(n);
      c.pending -= static_cast<std::size_t>(n);
      if (chunk.offset < chunk.bytes.size()) break;  // the socket is full
      c.out.pop_front();
    }
    if (c.close_after_flush && c.out.empty()) c.dead = true;
  }
}

std::vector<int> SocketServer::reap() {
  std::vector<int> gone;
  std::lock_guard lock(mutex_);
  for (auto it = conns_.begin(); it != conns_.end();) {
    if (it->second.dead) {
      ::close(it->second.fd);
      gone.push_back(it->first);
      it = conns_.erase(it);
    } else {
      ++it;
    }
  }
  return gone;
}

}  // namespace rfgrasp::sim
