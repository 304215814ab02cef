#include "sim/llrp_emulator/llrp_emulator.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <thread>

#include "sim/llrp_emulator/llrp_messages.hpp"
#include "sim/llrp_emulator/llrp_reader_model.hpp"

namespace rfgrasp::sim {

namespace {

using llrp::Bytes;
using llrp::Outgoing;

constexpr std::uint16_t kConnectionRefused = 2;  // a client initiated connection exists
constexpr int kMaxPollMs = 500;

std::unexpected<Error> sysFail(const std::string& what) {
  return fail(ErrorCode::kUnavailable,
              fmt::format("LLRP emulator: {} failed: {}", what, std::strerror(errno)));
}

void closeFd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

// Writes all of `bytes`, waiting for room up to a second at a time; a peer that stops reading
// loses the rest (as with a cut cable).
void sendAll(int fd, const Bytes& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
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

}  // namespace

struct LlrpEmulator::Impl {
  struct Queued {
    Bytes bytes;
    double due_s = 0.0;
  };

  Impl(hw::RfReader& reader, const LlrpEmulatorOptions& o) : options(o), model(reader, o) {}

  ~Impl() {
    stopping = true;
    wake();
    if (thread.joinable()) thread.join();
    closeFd(client_fd);
    closeFd(listen_fd);
    closeFd(wake_fd);
  }

  double now_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - epoch).count();
  }

  void wake() const {
    if (wake_fd < 0) return;
    const std::uint64_t one = 1;
    [[maybe_unused]] const auto n = ::write(wake_fd, &one, sizeof one);
  }

  Expected<void> open() {
    wake_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (wake_fd < 0) return sysFail("creating an eventfd");
    listen_fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (listen_fd < 0) return sysFail("creating the TCP socket");
    const int yes = 1;
    ::setsockopt(listen_fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(options.port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(listen_fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      return sysFail(fmt::format("binding 127.0.0.1:{}", options.port));
    }
    if (::listen(listen_fd, 4) != 0) return sysFail("listening on TCP");
    socklen_t len = sizeof addr;
    ::getsockname(listen_fd, reinterpret_cast<sockaddr*>(&addr), &len);
    port = ntohs(addr.sin_port);
    return {};
  }

  // Queues what the model produced (under mu). Silence loses it; reports wait out the delay.
  void enqueue(std::vector<Outgoing>& out, double now) {
    for (auto& o : out) {
      if (silent || client_fd < 0) continue;
      outbox.push_back({std::move(o.bytes), now + (o.is_report ? report_delay_s : 0.0)});
    }
    out.clear();
  }

  // Sends what is due, in order of queueing (under mu).
  void sendDue(double now) {
    for (auto it = outbox.begin(); it != outbox.end();) {
      if (it->due_s > now) {
        ++it;
        continue;
      }
      if (client_fd >= 0) sendAll(client_fd, it->bytes);
      it = outbox.erase(it);
    }
  }

  void closeClient() {
    closeFd(client_fd);
    connected = false;
    outbox.clear();
    inbuf.clear();
    model.onDisconnect();
  }

  void acceptClients(double now) {
    for (;;) {
      const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) return;
      const int yes = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
      if (client_fd >= 0) {
        if (!silent) sendAll(fd, llrp::connectionAttemptEvent(model.nextId(), kConnectionRefused));
        ::close(fd);
        continue;
      }
      if (!powered) {  // off the network: the attempt goes nowhere
        ::close(fd);
        continue;
      }
      client_fd = fd;
      connected = true;
      std::vector<Outgoing> out;
      model.onConnect(now, out);
      enqueue(out, now);
    }
  }

  // Frames and answers what the client sent; false when the connection is to be closed.
  bool serveInput(double now) {
    std::uint8_t chunk[4096];
    for (;;) {
      const ssize_t n = ::recv(client_fd, chunk, sizeof chunk, 0);
      if (n > 0) {
        inbuf.insert(inbuf.end(), chunk, chunk + n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
      return false;  // closed by the peer, or failed
    }
    std::vector<Outgoing> out;
    bool keep_open = true;
    std::size_t used = 0;
    while (keep_open && inbuf.size() - used >= llrp::kHeaderBytes) {
      const std::span<const std::uint8_t> rest = std::span(inbuf).subspan(used);
      const llrp::Header h = llrp::readHeader(rest);
      if (h.length < llrp::kHeaderBytes || h.length > llrp::kMaxMessageBytes) {
        // The stream cannot be framed any further: what is buffered is dropped.
        out.push_back(
            {llrp::errorMessage(h.id, llrp::Status{llrp::status::kFieldError,
                                                   fmt::format("message length {} is "
                                                               "outside 10..{}",
                                                               h.length, llrp::kMaxMessageBytes)}),
             false});
        used = inbuf.size();
        break;
      }
      if (rest.size() < h.length) break;
      received.push_back(h.type);
      if (h.type == llrp::msg::kStartRoSpec && fault_after_starts >= 0 &&
          ++rospec_starts > fault_after_starts) {
        // The fault plan: this cycle never runs.
        fault_after_starts = -1;
        if (fault_silent) {
          silent = true;
          outbox.clear();
        } else {
          powered = false;
        }
        if (!powered) return false;
      }
      const auto body = rest.subspan(llrp::kHeaderBytes, h.length - llrp::kHeaderBytes);
      if (h.version != llrp::kVersion) {
        out.push_back(
            {llrp::errorMessage(h.id, llrp::Status{llrp::status::kUnsupportedVersion,
                                                   fmt::format("LLRP version {} is not supported "
                                                               "(1 only)",
                                                               h.version)}),
             false});
      } else {
        keep_open = model.handle(h, body, now, out);
      }
      used += h.length;
    }
    inbuf.erase(inbuf.begin(), inbuf.begin() + static_cast<std::ptrdiff_t>(used));
    enqueue(out, now);
    return keep_open;
  }

  void serve() {
    std::vector<Outgoing> out;
    while (!stopping) {
      int timeout_ms = kMaxPollMs;
      {
        std::lock_guard lock(mu);
        const double now = now_s();
        model.tick(now, out);
        enqueue(out, now);
        sendDue(now);
        double due = model.nextDue_s();
        for (const auto& q : outbox) due = std::min(due, q.due_s);
        if (due - now < kMaxPollMs / 1000.0) {
          timeout_ms = std::max(0, static_cast<int>(std::ceil((due - now) * 1000.0)));
        }
      }
      pollfd fds[3] = {{wake_fd, POLLIN, 0}, {listen_fd, POLLIN, 0}, {client_fd, POLLIN, 0}};
      const int nfds = client_fd >= 0 ? 3 : 2;
      if (::poll(fds, static_cast<nfds_t>(nfds), timeout_ms) < 0 && errno != EINTR) break;
      std::lock_guard lock(mu);
      const double now = now_s();
      if ((fds[0].revents & POLLIN) != 0) {
        std::uint64_t count = 0;
        [[maybe_unused]] const auto n = ::read(wake_fd, &count, sizeof count);
      }
      if (drop_requested) {
        drop_requested = false;
        if (client_fd >= 0) closeClient();
      }
      if (nfds == 3 && client_fd >= 0 && (fds[2].revents & (POLLIN | POLLHUP | POLLERR)) != 0) {
        const bool keep_open = serveInput(now);
        sendDue(now);
        if (!keep_open) closeClient();
      }
      if ((fds[1].revents & POLLIN) != 0) acceptClients(now);
    }
    std::lock_guard lock(mu);
    if (client_fd >= 0) {
      if (!silent) sendAll(client_fd, llrp::connectionCloseEvent(model.nextId()));
      closeClient();
    }
  }

  // Queues one message a fault injection makes, and wakes the serve thread to send it.
  void inject(Bytes bytes) {
    {
      std::lock_guard lock(mu);
      std::vector<Outgoing> out;
      out.push_back({std::move(bytes), false});
      enqueue(out, now_s());
    }
    wake();
  }

  LlrpEmulatorOptions options;
  const std::chrono::steady_clock::time_point epoch = std::chrono::steady_clock::now();
  int listen_fd = -1, wake_fd = -1, port = 0;
  std::atomic<bool> stopping{false};
  std::atomic<bool> connected{false};
  std::thread thread;

  mutable std::mutex mu;  // guards everything below
  llrp::ReaderModel model;
  std::vector<std::uint16_t> received;
  std::vector<Queued> outbox;
  Bytes inbuf;
  int client_fd = -1;  // written by the serve thread only
  bool silent = false;
  bool powered = true;
  int rospec_starts = 0, fault_after_starts = -1;
  bool fault_silent = false;
  bool drop_requested = false;
  double report_delay_s = 0.0;
};

Expected<std::unique_ptr<LlrpEmulator>> LlrpEmulator::start(hw::RfReader& reader,
                                                            const LlrpEmulatorOptions& options) {
  if (options.port < 0 || options.port > 65535) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("LLRP emulator: port {} is outside 0..65535", options.port));
  }
  const auto& plan = options.channel_plan;
  if (plan.channel_count < 1 || plan.channel_count > 65535 || !(plan.channel_spacing_hz > 0.0) ||
      !(plan.first_channel_hz > 0.0)) {
    return fail(ErrorCode::kInvalidArgument,
                "LLRP emulator: the channel plan needs at least one channel, a positive first "
                "frequency and a positive spacing");
  }
  if (!(options.read_slice_s > 0.0) || !(options.time_scale > 0.0)) {
    return fail(ErrorCode::kInvalidArgument,
                "LLRP emulator: read_slice_s and time_scale must be positive");
  }
  if (!(options.transmit_power_step_db > 0.0) ||
      options.max_transmit_power_dbm < options.min_transmit_power_dbm) {
    return fail(ErrorCode::kInvalidArgument,
                "LLRP emulator: the transmit power table needs min <= max and a positive step");
  }
  auto impl = std::make_unique<Impl>(reader, options);
  if (auto opened = impl->open(); !opened) return std::unexpected(opened.error());
  impl->thread = std::thread([p = impl.get()] { p->serve(); });
  return std::unique_ptr<LlrpEmulator>(new LlrpEmulator(std::move(impl)));
}

LlrpEmulator::LlrpEmulator(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LlrpEmulator::~LlrpEmulator() = default;

int LlrpEmulator::port() const { return impl_->port; }

std::vector<std::uint16_t> LlrpEmulator::receivedMessageTypes() const {
  std::lock_guard lock(impl_->mu);
  return impl_->received;
}

bool LlrpEmulator::connected() const { return impl_->connected; }

std::vector<LlrpRoSpecStatus> LlrpEmulator::roSpecs() const {
  std::lock_guard lock(impl_->mu);
  return impl_->model.roSpecs();
}

Expected<void> LlrpEmulator::setAntennaConnected(int antenna_port, bool connected) {
  Expected<void> result;
  {
    std::lock_guard lock(impl_->mu);
    std::vector<Outgoing> out;
    result = impl_->model.setAntennaConnected(antenna_port, connected, out);
    impl_->enqueue(out, impl_->now_s());
  }
  impl_->wake();
  return result;
}

void LlrpEmulator::dropConnection() {
  {
    std::lock_guard lock(impl_->mu);
    impl_->drop_requested = true;
  }
  impl_->wake();
}

void LlrpEmulator::setPowered(bool powered) {
  {
    std::lock_guard lock(impl_->mu);
    impl_->powered = powered;
    if (!powered) impl_->drop_requested = true;
  }
  impl_->wake();
}

void LlrpEmulator::planFault(int after_rospec_starts, bool silent) {
  std::lock_guard lock(impl_->mu);
  impl_->rospec_starts = 0;
  impl_->fault_after_starts = after_rospec_starts;
  impl_->fault_silent = silent;
}

void LlrpEmulator::setReportDelay(double delay_s) {
  std::lock_guard lock(impl_->mu);
  impl_->report_delay_s = std::max(0.0, delay_s);
}

void LlrpEmulator::setSilent(bool silent) {
  std::lock_guard lock(impl_->mu);
  impl_->silent = silent;
  if (silent) impl_->outbox.clear();
}

void LlrpEmulator::sendMalformedMessage() {
  std::uint32_t id = 0;
  {
    std::lock_guard lock(impl_->mu);
    id = impl_->model.nextId();
  }
  impl_->inject(llrp::malformedReport(id));
}

void LlrpEmulator::sendReportBufferWarning(int fill_percent) {
  std::uint32_t id = 0;
  {
    std::lock_guard lock(impl_->mu);
    id = impl_->model.nextId();
  }
  impl_->inject(llrp::reportBufferLevelWarning(
      id, static_cast<std::uint8_t>(std::clamp(fill_percent, 0, 100))));
}

void LlrpEmulator::sendReportBufferOverflow() {
  std::uint32_t id = 0;
  {
    std::lock_guard lock(impl_->mu);
    id = impl_->model.nextId();
  }
  impl_->inject(llrp::reportBufferOverflowEvent(id));
}

}  // namespace rfgrasp::sim
