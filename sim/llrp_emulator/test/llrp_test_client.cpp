#include "sim/llrp_emulator/test/llrp_test_client.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>

namespace rfgrasp::sim::llrp_test {

namespace {

double nowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Value sizes of the TV parameters the reader sends (LLRP 1.0.1 section 16.2.7.3).
std::size_t tvSize(std::uint8_t type) {
  switch (type) {
    case 6:
      return 1;
    case 1:
    case 7:
    case 8:
    case 10:
    case 11:
    case 12:
    case 14:
      return 2;
    case 9:
    case 16:
      return 4;
    case 2:
    case 3:
    case 4:
    case 5:
      return 8;
    case 13:
      return 12;
    default:
      return 0;
  }
}

}  // namespace

std::unique_ptr<TestClient> TestClient::connect(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return nullptr;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return nullptr;
  }
  return std::unique_ptr<TestClient>(new TestClient(fd));
}

TestClient::~TestClient() {
  if (fd_ >= 0) ::close(fd_);
}

bool TestClient::sendRaw(const Bytes& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

bool TestClient::send(std::uint16_t type, std::uint32_t id, const Bytes& body) {
  Bytes m;
  be16(m, static_cast<std::uint16_t>((1 << 10) | type));
  be32(m, static_cast<std::uint32_t>(10 + body.size()));
  be32(m, id);
  m.insert(m.end(), body.begin(), body.end());
  return sendRaw(m);
}

bool TestClient::fill(std::size_t n, double deadline_s) {
  while (buf_.size() < n && !eof_) {
    const double left_s = deadline_s - nowS();
    if (left_s <= 0) return false;
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left_s * 1000) + 1) <= 0) continue;
    std::uint8_t chunk[4096];
    const ssize_t got = ::recv(fd_, chunk, sizeof chunk, 0);
    if (got <= 0) {
      eof_ = true;
      break;
    }
    buf_.insert(buf_.end(), chunk, chunk + got);
  }
  return buf_.size() >= n;
}

std::optional<RawMessage> TestClient::receive(double timeout_s) {
  const double deadline = nowS() + timeout_s;
  if (!fill(10, deadline)) return std::nullopt;
  const std::uint32_t length = rd32(buf_, 2);
  if (length < 10 || !fill(length, deadline)) return std::nullopt;
  RawMessage m;
  m.version = static_cast<std::uint8_t>((buf_[0] >> 2) & 0x7);
  m.type = static_cast<std::uint16_t>(((buf_[0] & 0x3) << 8) | buf_[1]);
  m.id = rd32(buf_, 6);
  std::size_t body_at = 10;
  if (m.type == 1023 && length >= 15) {
    m.vendor = rd32(buf_, 10);
    m.subtype = buf_[14];
    body_at = 15;
  }
  m.body.assign(buf_.begin() + static_cast<std::ptrdiff_t>(body_at),
                buf_.begin() + static_cast<std::ptrdiff_t>(length));
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(length));
  return m;
}

std::optional<RawMessage> TestClient::receiveType(std::uint16_t type, double timeout_s) {
  const double deadline = nowS() + timeout_s;
  for (;;) {
    auto m = receive(deadline - nowS());
    if (!m || m->type == type) return m;
  }
}

bool TestClient::closedByPeer(double timeout_s) {
  const double deadline = nowS() + timeout_s;
  while (nowS() < deadline) {
    if (!receive(deadline - nowS()) && eof_) return true;
  }
  return eof_;
}

void be8(Bytes& b, std::uint8_t v) { b.push_back(v); }
void be16(Bytes& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v >> 8));
  b.push_back(static_cast<std::uint8_t>(v));
}
void be32(Bytes& b, std::uint32_t v) {
  be16(b, static_cast<std::uint16_t>(v >> 16));
  be16(b, static_cast<std::uint16_t>(v));
}

Bytes tlv(std::uint16_t type, const Bytes& value) {
  Bytes b;
  be16(b, type);
  be16(b, static_cast<std::uint16_t>(4 + value.size()));
  b.insert(b.end(), value.begin(), value.end());
  return b;
}

Bytes customParam(std::uint32_t vendor, std::uint32_t subtype, const Bytes& value) {
  Bytes v;
  be32(v, vendor);
  be32(v, subtype);
  v.insert(v.end(), value.begin(), value.end());
  return tlv(1023, v);
}

Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes b;
  for (const auto& p : parts) b.insert(b.end(), p.begin(), p.end());
  return b;
}

std::uint16_t rd16(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint16_t>((b[at] << 8) | b[at + 1]);
}
std::uint32_t rd32(std::span<const std::uint8_t> b, std::size_t at) {
  return (std::uint32_t{rd16(b, at)} << 16) | rd16(b, at + 2);
}
std::uint64_t rd64(std::span<const std::uint8_t> b, std::size_t at) {
  return (std::uint64_t{rd32(b, at)} << 32) | rd32(b, at + 4);
}

std::vector<RawParam> params(std::span<const std::uint8_t> bytes, bool* ok) {
  std::vector<RawParam> out;
  std::size_t at = 0;
  if (ok) *ok = true;
  while (at < bytes.size()) {
    RawParam p;
    std::size_t end = 0;
    if (bytes[at] & 0x80) {
      p.tv = true;
      p.type = bytes[at] & 0x7F;
      const std::size_t n = tvSize(static_cast<std::uint8_t>(p.type));
      end = at + 1 + n;
      if (n == 0 || end > bytes.size()) break;
      p.value.assign(bytes.begin() + static_cast<std::ptrdiff_t>(at + 1),
                     bytes.begin() + static_cast<std::ptrdiff_t>(end));
    } else {
      if (at + 4 > bytes.size()) break;
      p.type = rd16(bytes, at) & 0x3FF;
      end = at + rd16(bytes, at + 2);
      if (end < at + 4 || end > bytes.size()) break;
      std::size_t value_at = at + 4;
      if (p.type == 1023 && end >= at + 12) {
        p.vendor = rd32(bytes, at + 4);
        p.subtype = rd32(bytes, at + 8);
        value_at = at + 12;
      }
      p.value.assign(bytes.begin() + static_cast<std::ptrdiff_t>(value_at),
                     bytes.begin() + static_cast<std::ptrdiff_t>(end));
    }
    out.push_back(std::move(p));
    at = end;
  }
  if (ok) *ok = at == bytes.size();
  return out;
}

const RawParam* find(const std::vector<RawParam>& ps, std::uint16_t type, std::uint32_t subtype) {
  for (const auto& p : ps) {
    if (p.type == type && (type != 1023 || p.subtype == subtype)) return &p;
  }
  return nullptr;
}

std::uint16_t statusCode(const RawMessage& m) {
  const auto ps = params(m.body);
  const RawParam* s = find(ps, 287);
  return s && s->value.size() >= 2 ? rd16(s->value, 0) : 0xFFFF;
}

}  // namespace rfgrasp::sim::llrp_test
