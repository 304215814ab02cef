#include "drivers/llrp/test/fake_reader.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

namespace rfgrasp::drivers::llrp::testing {

namespace {

// Reads exactly n bytes unless stopped or closed.
bool readExact(int fd, std::uint8_t* out, std::size_t n, const std::atomic<bool>& stop) {
  std::size_t got = 0;
  while (got < n) {
    if (stop) return false;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const ssize_t r = ::recv(fd, out + got, n - got, 0);
    if (r <= 0) return false;
    got += static_cast<std::size_t>(r);
  }
  return true;
}

}  // namespace

void FakeSession::send(const B& bytes) const {
  (void)::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
}

FakeReader::FakeReader(FakeScript script) : script_(std::move(script)) {
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  ::listen(listen_fd_, 4);
  socklen_t len = sizeof addr;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
  thread_ = std::thread([this] { serve(); });
}

FakeReader::~FakeReader() {
  stop_ = true;
  thread_.join();
  ::close(listen_fd_);
}

std::vector<unsigned> FakeReader::received() const {
  std::lock_guard lock(mutex_);
  return received_;
}

void FakeReader::serve() {
  while (!stop_) {
    pollfd p{listen_fd_, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const int fd = ::accept(listen_fd_, nullptr, nullptr);
    if (fd < 0) continue;
    ++connections_;
    session(fd);
    ::close(fd);
  }
}

void FakeReader::session(int fd) {
  const FakeSession out{fd};
  out.send(readerEvent(tlv(256, u16(script_.connection_status))));
  if (script_.connection_status != 0) return;
  while (!stop_) {
    std::uint8_t header[10];
    if (!readExact(fd, header, sizeof header, stop_)) return;
    const unsigned type = (header[0] << 8 | header[1]) & 0x3FF;
    const std::uint32_t length = static_cast<std::uint32_t>(header[2]) << 24 |
                                 static_cast<std::uint32_t>(header[3]) << 16 |
                                 static_cast<std::uint32_t>(header[4]) << 8 | header[5];
    const std::uint32_t id = static_cast<std::uint32_t>(header[6]) << 24 |
                             static_cast<std::uint32_t>(header[7]) << 16 |
                             static_cast<std::uint32_t>(header[8]) << 8 | header[9];
    B body(length - 10);
    if (!body.empty() && !readExact(fd, body.data(), body.size(), stop_)) return;
    {
      std::lock_guard lock(mutex_);
      received_.push_back(type);
    }
    switch (type) {
      case 1023:  // IMPINJ_ENABLE_EXTENSIONS
        out.send(message(1023, id, cat({u32(25882), B{22}, status(0)})));
        break;
      case 1:
        out.send(capabilitiesResponse(id, script_.antennas));
        break;
      case 3:
        out.send(message(13, id, status(script_.set_config_status, script_.set_config_text)));
        break;
      case 22:
        out.send(message(32, id, status(0)));
        if (script_.on_start && !script_.on_start(out, cycles_++)) return;
        break;
      case 14:
        out.send(message(4, id, status(0)));
        return;
      case 72:  // KEEPALIVE_ACK
        break;
      default:  // DELETE/ADD/STOP/ENABLE_ROSPEC
        out.send(message(type + 10, id, status(0)));
    }
  }
}

}  // namespace rfgrasp::drivers::llrp::testing
