#include "sim/robotiq_emulator/robotiq_emulator.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <pty.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

namespace rfgrasp::sim {

namespace {

using Bytes = std::vector<std::uint8_t>;

// An RTU frame ends at a silence on the line; a pseudo-terminal has no baud rate, so any pause
// this long ends one (it only matters for frames whose length the codec cannot tell).
constexpr int kRtuGapMs = 20;
constexpr std::size_t kMaxRtuFrame = 256;

std::unexpected<Error> sysFail(const std::string& what) {
  return fail(ErrorCode::kUnavailable,
              fmt::format("Robotiq emulator: {} failed: {}", what, std::strerror(errno)));
}

void closeFd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

// Writes all of `bytes` to a non-blocking descriptor, waiting for room up to a second; a
// peer that stops reading loses the rest (as a cut line would).
void sendAll(int fd, std::span<const std::uint8_t> bytes, bool socket) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = socket ? ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL)
                             : ::write(fd, bytes.data() + sent, bytes.size() - sent);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      pollfd p{fd, POLLOUT, 0};
      if (::poll(&p, 1, 1000) > 0) continue;
    }
    return;
  }
}

// A reply PDU garbled the way a master can notice without a checksum: a read's byte count two
// short of the data, a write reply's register count one off. Exceptions pass unchanged.
Bytes garble(Bytes pdu) {
  if (pdu.size() < 2 || (pdu[0] & 0x80) != 0) return pdu;
  if (pdu[0] == modbus::kReadHoldingRegisters || pdu[0] == modbus::kReadInputRegisters) {
    pdu[1] = static_cast<std::uint8_t>(pdu[1] - 2);
  } else {
    pdu.back() ^= 0x01;
  }
  return pdu;
}

}  // namespace

struct RobotiqEmulator::Impl {
  RobotiqEmulatorOptions options;
  std::unique_ptr<RobotiqRegisterModel> model;
  int stop_fd = -1;  // written once at shutdown and never read: it wakes every thread for good
  int kick_fd = -1;  // wakes the TCP thread to drop its connections
  int listen_fd = -1, port = 0;
  int master_fd = -1, slave_fd = -1;
  std::string rtu_path;
  std::thread tcp_thread, rtu_thread;

  std::atomic<bool> silent{false};
  std::atomic<double> delay_s{0.0};
  std::atomic<ReplyCorruption> corruption{ReplyCorruption::kNone};
  std::atomic<std::uint64_t> requests{0};
  std::mutex drop_mutex;
  std::condition_variable drop_done;
  std::uint64_t drops_asked = 0, drops_done = 0;

  ~Impl() {
    if (stop_fd >= 0) {
      const std::uint64_t one = 1;
      [[maybe_unused]] const auto n = ::write(stop_fd, &one, sizeof one);
    }
    if (tcp_thread.joinable()) tcp_thread.join();
    if (rtu_thread.joinable()) rtu_thread.join();
    closeFd(listen_fd);
    closeFd(master_fd);
    closeFd(slave_fd);
    closeFd(kick_fd);
    closeFd(stop_fd);
  }

  // Waits out the configured reply delay; false when the emulator is shutting down.
  bool delayReply() const {
    const double d = delay_s.load();
    if (d <= 0.0) return true;
    pollfd p{stop_fd, POLLIN, 0};
    return ::poll(&p, 1, static_cast<int>(d * 1000.0)) == 0;
  }

  Expected<void> openTcp() {
    listen_fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (listen_fd < 0) return sysFail("creating the TCP socket");
    const int yes = 1;
    ::setsockopt(listen_fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(options.tcp_port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(listen_fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      return sysFail(fmt::format("binding 127.0.0.1:{}", options.tcp_port));
    }
    if (::listen(listen_fd, 8) != 0) return sysFail("listening on TCP");
    socklen_t len = sizeof addr;
    ::getsockname(listen_fd, reinterpret_cast<sockaddr*>(&addr), &len);
    port = ntohs(addr.sin_port);
    return {};
  }

  Expected<void> openRtu() {
    if (::openpty(&master_fd, &slave_fd, nullptr, nullptr, nullptr) != 0) {
      return sysFail("opening a pseudo-terminal");
    }
    termios tio{};
    ::tcgetattr(slave_fd, &tio);
    ::cfmakeraw(&tio);  // binary frames: no echo, no line editing, no CR/LF translation
    ::tcsetattr(slave_fd, TCSANOW, &tio);
    char name[128] = {};
    if (::ptsname_r(master_fd, name, sizeof name) != 0)
      return sysFail("naming the pseudo-terminal");
    rtu_path = name;
    ::fcntl(master_fd, F_SETFL, ::fcntl(master_fd, F_GETFL) | O_NONBLOCK);
    ::fcntl(master_fd, F_SETFD, FD_CLOEXEC);
    ::fcntl(slave_fd, F_SETFD, FD_CLOEXEC);
    return {};
  }

  // ---- Modbus TCP ----

  struct Client {
    int fd = -1;
    Bytes buffer;
  };

  void serveTcp() {
    std::vector<Client> clients;
    const auto closeAll = [&] {
      for (auto& c : clients) closeFd(c.fd);
      clients.clear();
    };
    for (;;) {
      std::vector<pollfd> fds{{stop_fd, POLLIN, 0}, {kick_fd, POLLIN, 0}, {listen_fd, POLLIN, 0}};
      for (const auto& c : clients) fds.push_back({c.fd, POLLIN, 0});
      if (::poll(fds.data(), fds.size(), -1) < 0 && errno != EINTR) break;
      if (fds[0].revents != 0) break;
      if (fds[1].revents != 0) {
        std::uint64_t n = 0;
        [[maybe_unused]] const auto r = ::read(kick_fd, &n, sizeof n);
        closeAll();
        std::lock_guard lock(drop_mutex);
        drops_done = drops_asked;
        drop_done.notify_all();
        continue;  // the client list changed under the poll set
      }
      if (fds[2].revents & POLLIN) {
        const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (fd >= 0) {
          const int yes = 1;
          ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
          clients.push_back({fd, {}});
        }
      }
      for (std::size_t i = 0; i + 3 < fds.size(); ++i) {
        if (fds[i + 3].revents == 0) continue;
        Client& c = clients[i];
        std::uint8_t chunk[512];
        const ssize_t n = ::recv(c.fd, chunk, sizeof chunk, 0);
        if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
        if (n <= 0 || !serveTcpFrames(c, std::span(chunk, static_cast<std::size_t>(n)))) {
          closeFd(c.fd);
        }
      }
      std::erase_if(clients, [](const Client& c) { return c.fd < 0; });
    }
    closeAll();
  }

  // Serves the complete frames in the client's buffer; false when the peer broke the protocol
  // (a Modbus TCP server then closes the connection).
  bool serveTcpFrames(Client& c, std::span<const std::uint8_t> chunk) {
    c.buffer.insert(c.buffer.end(), chunk.begin(), chunk.end());
    while (auto h = modbus::parseMbap(c.buffer)) {
      if (h->protocol_id != 0 || h->length < 2 || h->length > 254) return false;
      const std::size_t total = 6u + h->length;
      if (c.buffer.size() < total) break;
      const Bytes frame(c.buffer.begin(), c.buffer.begin() + static_cast<std::ptrdiff_t>(total));
      c.buffer.erase(c.buffer.begin(), c.buffer.begin() + static_cast<std::ptrdiff_t>(total));
      ++requests;
      const auto pdu = std::span(frame).subspan(modbus::kMbapSize);
      const int unit = h->unit_id;
      // A gateway answers for the unit behind it; 0 and 255 address the server itself.
      const Bytes reply = unit == options.unit_id || unit == 0 || unit == 0xFF
                              ? modbus::servePdu(pdu, *model)
                              : modbus::exceptionPdu(pdu[0], modbus::kGatewayTargetFailed);
      if (silent.load()) continue;
      if (!delayReply()) return false;
      std::uint16_t tid = h->transaction_id;
      auto reply_unit = static_cast<std::uint8_t>(unit);
      const ReplyCorruption how = corruption.load();
      if (how == ReplyCorruption::kWrongUnitId) ++reply_unit;
      if (how == ReplyCorruption::kWrongTransactionId) ++tid;
      Bytes out = modbus::mbapFrame(tid, reply_unit,
                                    how == ReplyCorruption::kCorrupted ? garble(reply) : reply);
      if (how == ReplyCorruption::kTruncated) out.resize(out.size() / 2);
      sendAll(c.fd, out, true);
    }
    return true;
  }

  // ---- Modbus RTU ----

  void serveRtu() {
    Bytes buffer;
    for (;;) {
      pollfd fds[2] = {{stop_fd, POLLIN, 0}, {master_fd, POLLIN, 0}};
      const int ready = ::poll(fds, 2, buffer.empty() ? -1 : kRtuGapMs);
      if (ready < 0 && errno != EINTR) break;
      if (fds[0].revents != 0) break;
      if (ready == 0) {
        // A silence: whatever is buffered is one frame (of a function the codec cannot size),
        // or garbage to drop.
        if (buffer.size() >= 4 && modbus::crcValid(buffer)) serveRtuFrame(buffer);
        buffer.clear();
        continue;
      }
      if (fds[1].revents & POLLIN) {
        std::uint8_t chunk[512];
        const ssize_t n = ::read(master_fd, chunk, sizeof chunk);
        if (n > 0) buffer.insert(buffer.end(), chunk, chunk + n);
      } else if (fds[1].revents & (POLLHUP | POLLERR)) {
        // No reader on the slave side for a moment; the emulator holds it open, so this is
        // rare and short.
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      while (!buffer.empty()) {
        const auto len = modbus::rtuRequestLength(buffer);
        if (!len || *len == 0 || buffer.size() < *len) break;
        const Bytes frame(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(*len));
        if (!modbus::crcValid(frame)) {
          buffer.clear();  // resynchronise at the next silence, as a serial slave does
          break;
        }
        buffer.erase(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(*len));
        serveRtuFrame(frame);
      }
      if (buffer.size() > kMaxRtuFrame) buffer.clear();
    }
  }

  void serveRtuFrame(std::span<const std::uint8_t> frame) {
    const int unit = frame[0];
    if (unit != options.unit_id && unit != 0) return;  // another slave's request
    ++requests;
    const Bytes reply = modbus::servePdu(frame.subspan(1, frame.size() - 3), *model);
    if (unit == 0 || silent.load()) return;  // broadcasts are never answered
    if (!delayReply()) return;
    const ReplyCorruption how = corruption.load();
    Bytes out{static_cast<std::uint8_t>(unit)};
    if (how == ReplyCorruption::kWrongUnitId || how == ReplyCorruption::kWrongTransactionId) {
      out[0] = static_cast<std::uint8_t>(unit + 1);
    }
    out.insert(out.end(), reply.begin(), reply.end());
    out = modbus::withCrc(std::move(out));
    if (how == ReplyCorruption::kCorrupted) out.back() ^= 0xFF;
    if (how == ReplyCorruption::kTruncated) out.resize(out.size() / 2);
    sendAll(master_fd, out, false);
  }
};

RobotiqEmulator::RobotiqEmulator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RobotiqEmulator::~RobotiqEmulator() = default;

Expected<std::unique_ptr<RobotiqEmulator>> RobotiqEmulator::start(
    hw::Gripper& backend, const RobotiqEmulatorOptions& options) {
  if (options.unit_id < 1 || options.unit_id > 247) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("Robotiq emulator unit_id {} is outside 1..247", options.unit_id));
  }
  if (options.tcp_port < 0 || options.tcp_port > 65535) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("Robotiq emulator tcp_port {} is outside 0..65535", options.tcp_port));
  }
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->model = std::make_unique<RobotiqRegisterModel>(backend, options.model);
  impl->stop_fd = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  impl->kick_fd = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (impl->stop_fd < 0 || impl->kick_fd < 0) return sysFail("creating an eventfd");
  if (options.tcp) {
    if (auto ok = impl->openTcp(); !ok) return std::unexpected(ok.error());
    impl->tcp_thread = std::thread([p = impl.get()] { p->serveTcp(); });
  }
  if (options.rtu) {
    if (auto ok = impl->openRtu(); !ok) return std::unexpected(ok.error());
    impl->rtu_thread = std::thread([p = impl.get()] { p->serveRtu(); });
  }
  return std::unique_ptr<RobotiqEmulator>(new RobotiqEmulator(std::move(impl)));
}

int RobotiqEmulator::tcpPort() const { return impl_->port; }
const std::string& RobotiqEmulator::rtuDevice() const { return impl_->rtu_path; }
RobotiqRegisterModel& RobotiqEmulator::model() { return *impl_->model; }
void RobotiqEmulator::setSilent(bool silent) { impl_->silent = silent; }
void RobotiqEmulator::setReplyDelay(double delay_s) { impl_->delay_s = delay_s; }
void RobotiqEmulator::setCorruption(ReplyCorruption corruption) { impl_->corruption = corruption; }
std::uint64_t RobotiqEmulator::requestCount() const { return impl_->requests.load(); }

void RobotiqEmulator::dropConnections() {
  if (!impl_->tcp_thread.joinable()) return;
  std::unique_lock lock(impl_->drop_mutex);
  const std::uint64_t ticket = ++impl_->drops_asked;
  const std::uint64_t one = 1;
  [[maybe_unused]] const auto n = ::write(impl_->kick_fd, &one, sizeof one);
  // Returns once the connections are closed, so that a test's next request meets the drop.
  impl_->drop_done.wait_for(lock, std::chrono::seconds(2),
                            [&] { return impl_->drops_done >= ticket; });
}

}  // namespace rfgrasp::sim
