#include "sim/ur_emulator/test/test_support.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <bit>
#include <cstring>
#include <thread>

#include "sim/drivers/testing/one_box_scene.hpp"

namespace rfgrasp::sim::test {

JointVector testStartQ() {
  JointVector q;
  q << geometry::kPi, -1.2, 1.0, -1.37, -1.57, 0.0;
  return q;
}

TestCell makeTestCell() {
  TestCell t;
  auto m = robot::RobotModel::loadFile(std::string(RFGRASP_SOURCE_DIR) +
                                       "/configs/robots/ur5e_cell.urdf");
  EXPECT_TRUE(m) << (m ? "" : m.error().message);
  if (!m) return t;
  t.robot.emplace(std::move(*m));
  t.scene = testing::oneBoxScene("ur-emulator-test");
  auto cell = SimCell::create(t.scene, *t.robot, SimCellOptions{});
  EXPECT_TRUE(cell) << (cell ? "" : cell.error().message);
  if (cell) t.cell = std::move(*cell);
  return t;
}

bool waitFor(const std::function<bool()>& done, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(timeout_s));
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

std::string be16(std::uint16_t v) {
  return {static_cast<char>(v >> 8), static_cast<char>(v & 0xff)};
}
std::string be32(std::uint32_t v) { return be16(v >> 16) + be16(v & 0xffff); }
std::string beF64(double v) {
  const auto u = std::bit_cast<std::uint64_t>(v);
  return be32(static_cast<std::uint32_t>(u >> 32)) + be32(static_cast<std::uint32_t>(u));
}
std::uint16_t readBe16(std::string_view s, std::size_t at) {
  return static_cast<std::uint16_t>((static_cast<std::uint8_t>(s[at]) << 8) |
                                    static_cast<std::uint8_t>(s[at + 1]));
}
std::uint32_t readBe32(std::string_view s, std::size_t at) {
  return (static_cast<std::uint32_t>(readBe16(s, at)) << 16) | readBe16(s, at + 2);
}
double readBeF64(std::string_view s, std::size_t at) {
  const std::uint64_t u = (static_cast<std::uint64_t>(readBe32(s, at)) << 32) | readBe32(s, at + 4);
  return std::bit_cast<double>(u);
}

RawClient::RawClient(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &addr.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return;
  }
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  fd_ = fd;
}

RawClient::~RawClient() {
  if (fd_ >= 0) ::close(fd_);
}

bool RawClient::sendBytes(std::string_view bytes) {
  std::size_t sent = 0;
  while (fd_ >= 0 && sent < bytes.size()) {
    const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return fd_ >= 0;
}

bool RawClient::fill(std::size_t n, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(timeout_s));
  while (buf_.size() < n) {
    if (fd_ < 0 || closed_) return false;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() < 0) return false;
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count()) + 1) <= 0) continue;
    char chunk[65536];
    const ssize_t r = ::recv(fd_, chunk, sizeof chunk, 0);
    if (r <= 0) {
      closed_ = true;
      return false;
    }
    buf_.append(chunk, static_cast<std::size_t>(r));
  }
  return true;
}

bool RawClient::waitClosed(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(timeout_s));
  while (!closed_ && std::chrono::steady_clock::now() < deadline) {
    (void)fill(buf_.size() + 65536, 0.05);
  }
  return closed_;
}

bool RtdeClient::send(std::uint8_t type, std::string_view payload) {
  std::string p = be16(static_cast<std::uint16_t>(3 + payload.size()));
  p.push_back(static_cast<char>(type));
  p.append(payload);
  return raw_.sendBytes(p);
}

std::optional<RtdePacket> RtdeClient::receive(double timeout_s) {
  if (!raw_.fill(3, timeout_s)) return std::nullopt;
  const std::uint16_t size = readBe16(raw_.buffer(), 0);
  if (size < 3 || !raw_.fill(size, timeout_s)) return std::nullopt;
  RtdePacket p;
  p.type = static_cast<std::uint8_t>(raw_.buffer()[2]);
  p.payload = raw_.buffer().substr(3, size - 3);
  raw_.buffer().erase(0, size);
  if (p.type == 'M' && !p.payload.empty()) {
    const std::size_t len = static_cast<std::uint8_t>(p.payload[0]);
    messages_.push_back(p.payload.substr(1, len));
  }
  return p;
}

std::optional<RtdePacket> RtdeClient::receiveType(std::uint8_t type, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(timeout_s));
  while (std::chrono::steady_clock::now() < deadline) {
    const double left =
        std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    auto p = receive(std::max(0.001, left));
    if (!p) return std::nullopt;
    if (p->type == type) return p;
  }
  return std::nullopt;
}

std::optional<RtdePacket> RtdeClient::request(std::uint8_t type, std::string_view payload,
                                              double timeout_s) {
  if (!send(type, payload)) return std::nullopt;
  return receiveType(type, timeout_s);
}

bool RtdeClient::negotiate() {
  auto r = request('V', be16(2));
  return r && r->payload == std::string(1, '\1');
}

std::optional<RtdePacket> RtdeClient::setupOutputs(double frequency_hz, const std::string& names) {
  return request('O', beF64(frequency_hz) + names);
}

std::optional<RtdePacket> RtdeClient::setupInputs(const std::string& names) {
  return request('I', names);
}

bool RtdeClient::start() {
  auto r = request('S', "");
  return r && r->payload == std::string(1, '\1');
}

std::optional<std::string> DashboardClient::readLine(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(timeout_s));
  while (raw_.buffer().find('\n') == std::string::npos) {
    const double left =
        std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0.0 || !raw_.fill(raw_.buffer().size() + 1, left)) return std::nullopt;
  }
  const std::size_t nl = raw_.buffer().find('\n');
  std::string line = raw_.buffer().substr(0, nl);
  raw_.buffer().erase(0, nl + 1);
  return line;
}

std::optional<std::string> DashboardClient::command(const std::string& cmd, double timeout_s) {
  if (!raw_.sendBytes(cmd + "\n")) return std::nullopt;
  return readLine(timeout_s);
}

std::string driverProgram() {
  // Verbatim, the long line written in pieces.
  return R"(def rfgrasp_control():
  textmsg("rfgrasp control program started")
  last_beat = read_input_integer_register(24)
  missed = 0
  while True:
    beat = read_input_integer_register(24)
    if beat == last_beat:
      missed = missed + 1
    else:
      missed = 0
      last_beat = beat
    end
    if missed > 50:
      write_output_integer_register(24, -1)
      textmsg("rfgrasp: the driver's heartbeat stopped; stopping the arm")
      stopj(3.0)
      halt
    end
    mode = read_input_integer_register(25)
    if mode == 1:
)"
         "      q = [read_input_float_register(24), read_input_float_register(25), "
         "read_input_float_register(26), read_input_float_register(27), "
         "read_input_float_register(28), read_input_float_register(29)]\n"
         R"(      servoj(q, 0, 0, 0.002, 0.1, 300)
    elif mode == 2:
      stopj(3.0)
    else:
      sync()
    end
    write_output_integer_register(24, beat)
  end
end
)";
}

UrEmulatorOptions EmulatorTest::options() const {
  UrEmulatorOptions o;
  o.rtde_port = o.primary_port = o.secondary_port = o.dashboard_port = 0;
  o.controller.time_scale = 10.0;
  return o;
}

void EmulatorTest::SetUp() {
  cell_ = makeTestCell();
  ASSERT_TRUE(cell_.cell);
  auto e = UrEmulator::start(*cell_.cell, options());
  ASSERT_TRUE(e) << e.error().message;
  emulator_ = std::move(*e);
}

void EmulatorTest::TearDown() { emulator_.reset(); }

void EmulatorTest::sendScript(const std::string& script) {
  auto count = [&] {
    int n = 0;
    for (const auto& s : emu().receivedScripts()) n += s == script ? 1 : 0;
    return n;
  };
  const int before = count();
  RawClient c(emu().secondaryPort());
  ASSERT_TRUE(c.connected());
  ASSERT_TRUE(c.sendBytes(script));
  ASSERT_TRUE(waitFor([&] { return count() > before; })) << "the controller never got:\n" << script;
}

}  // namespace rfgrasp::sim::test
