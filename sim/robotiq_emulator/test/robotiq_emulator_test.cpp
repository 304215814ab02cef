// The emulator at the register level, over raw sockets and a raw pseudo-terminal: the frames a
// Modbus master sends and the bytes it gets back.
#include "sim/robotiq_emulator/robotiq_emulator.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>

#include "core/hw/testing/fakes.hpp"
#include "sim/robotiq_emulator/modbus_codec.hpp"

namespace rfgrasp::sim {
namespace {

using Bytes = std::vector<std::uint8_t>;
using namespace std::chrono_literals;

// A raw byte stream (a TCP socket or the pty's slave side) with deadline-bounded reads.
class Stream {
 public:
  explicit Stream(int fd) : fd_(fd) {}
  ~Stream() {
    if (fd_ >= 0) ::close(fd_);
  }
  Stream(const Stream&) = delete;
  Stream& operator=(const Stream&) = delete;
  void send(const Bytes& bytes) const {
    ASSERT_EQ(::write(fd_, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
  // Up to `n` bytes, whatever came within `timeout`; an empty result on end of stream.
  Bytes receive(std::size_t n, std::chrono::milliseconds timeout = 1000ms) const {
    Bytes out;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (out.size() < n) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) break;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) break;
      std::uint8_t buf[256];
      const ssize_t got = ::read(fd_, buf, std::min(sizeof buf, n - out.size()));
      if (got <= 0) break;
      out.insert(out.end(), buf, buf + got);
    }
    return out;
  }

 private:
  int fd_;
};

std::unique_ptr<Stream> connectTcp(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  return std::make_unique<Stream>(fd);
}

std::unique_ptr<Stream> openPty(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY);
  EXPECT_GE(fd, 0) << path;
  termios tio{};
  ::tcgetattr(fd, &tio);
  ::cfmakeraw(&tio);
  ::tcsetattr(fd, TCSANOW, &tio);
  return std::make_unique<Stream>(fd);
}

Bytes rtu(Bytes body) { return modbus::withCrc(std::move(body)); }

// Reply sizes: a write of several registers answers 8 bytes on RTU; a status read 11.
constexpr std::size_t kRtuWriteReply = 8, kRtuStatusReply = 11;
const Bytes kReadStatus = rtu({0x09, 0x04, 0x07, 0xD0, 0x00, 0x03});

Bytes rtuRequest(std::uint8_t action, std::uint8_t pr, std::uint8_t sp, std::uint8_t fr) {
  return rtu({0x09, 0x10, 0x03, 0xE8, 0x00, 0x03, 0x06, action, 0, 0, pr, sp, fr});
}

class RobotiqEmulatorTest : public ::testing::Test {
 protected:
  void start(RobotiqEmulatorOptions options = {}) {
    auto e = RobotiqEmulator::start(fake_, options);
    ASSERT_TRUE(e) << e.error().message;
    emulator_ = std::move(*e);
  }
  // Reads the status over RTU until `done` holds (or a second passes); the last reply.
  template <typename Done>
  Bytes pollRtu(const Stream& s, Done done) {
    Bytes reply;
    const auto deadline = std::chrono::steady_clock::now() + 1s;
    do {
      s.send(kReadStatus);
      reply = s.receive(kRtuStatusReply);
      if (reply.size() == kRtuStatusReply && done(reply)) break;
    } while (std::chrono::steady_clock::now() < deadline);
    return reply;
  }
  void setObjectWidth(double width_m) {
    emulator_->model().withBackend([&](hw::Gripper&) { fake_.setObjectWidth(width_m); });
  }
  hw::testing::FakeGripper fake_;
  std::unique_ptr<RobotiqEmulator> emulator_;
};

TEST_F(RobotiqEmulatorTest, AnswersTheManualsActivationFramesOverRtu) {
  start();
  ASSERT_FALSE(emulator_->rtuDevice().empty());
  auto pty = openPty(emulator_->rtuDevice());
  // The manual's frames, byte for byte: clear, activate, then the status once activated.
  pty->send({0x09, 0x10, 0x03, 0xE8, 0x00, 0x03, 0x06, 0, 0, 0, 0, 0, 0, 0x73, 0x30});
  EXPECT_EQ(pty->receive(kRtuWriteReply), (Bytes{0x09, 0x10, 0x03, 0xE8, 0x00, 0x03, 0x01, 0x30}));
  pty->send({0x09, 0x10, 0x03, 0xE8, 0x00, 0x03, 0x06, 0x01, 0, 0, 0, 0, 0, 0x72, 0xE1});
  EXPECT_EQ(pty->receive(kRtuWriteReply).size(), kRtuWriteReply);
  const Bytes status = pollRtu(*pty, [](const Bytes& r) { return r[3] == 0x31; });
  // gACT 1, gSTA 3; no fault; fingers open (gPO 0).
  EXPECT_EQ(status, (Bytes{0x09, 0x04, 0x06, 0x31, 0x00, 0x00, 0x00, 0x00, 0x00, 0x03, 0x72}));
}

TEST_F(RobotiqEmulatorTest, ClosesOnNothingAndOnAnObject) {
  start();
  auto pty = openPty(emulator_->rtuDevice());
  pty->send(rtuRequest(0x01, 0, 0, 0));
  ASSERT_EQ(pty->receive(kRtuWriteReply).size(), kRtuWriteReply);
  pollRtu(*pty, [](const Bytes& r) { return r[3] == 0x31; });
  pty->send(rtuRequest(0x09, 0xFF, 0xFF, 0xFF));
  ASSERT_EQ(pty->receive(kRtuWriteReply).size(), kRtuWriteReply);
  Bytes s = pollRtu(*pty, [](const Bytes& r) { return (r[3] >> 6) != 0; });
  EXPECT_EQ(s[3], 0xF9);  // gOBJ 3: at the requested position, nothing between the fingers
  EXPECT_EQ(s[6], 0xFF);  // gPR echo
  EXPECT_EQ(s[7], 0xFF);  // gPO: fully closed

  setObjectWidth(0.04);
  pty->send(rtuRequest(0x09, 0x00, 0xFF, 0xFF));  // open first
  ASSERT_EQ(pty->receive(kRtuWriteReply).size(), kRtuWriteReply);
  s = pollRtu(*pty, [](const Bytes& r) { return (r[3] >> 6) != 0 && r[6] == 0; });
  EXPECT_EQ(s[7], 0x00);
  pty->send(rtuRequest(0x09, 0xFF, 0x80, 0x00));
  ASSERT_EQ(pty->receive(kRtuWriteReply).size(), kRtuWriteReply);
  s = pollRtu(*pty, [](const Bytes& r) { return (r[3] >> 6) != 0 && r[6] == 0xFF; });
  EXPECT_EQ(s[3], 0xB9);  // gOBJ 2: stopped on an object while closing
  EXPECT_EQ(s[7], 135);   // 40 mm of 85 mm open
  EXPECT_GT(s[8], 0);     // some holding current
  EXPECT_EQ(emulator_->model().motionCount(), 3);
}

TEST_F(RobotiqEmulatorTest, CommandsBeforeActivationRaiseThePriorityFaults) {
  RobotiqEmulatorOptions o;
  o.model.activation_time_s = 60.0;  // stays "in progress" for the whole test
  start(o);
  auto pty = openPty(emulator_->rtuDevice());
  pty->send(rtuRequest(0x08, 0xFF, 0, 0));  // rGTO without rACT
  ASSERT_EQ(pty->receive(kRtuWriteReply).size(), kRtuWriteReply);
  pty->send(kReadStatus);
  Bytes s = pty->receive(kRtuStatusReply);
  ASSERT_EQ(s.size(), kRtuStatusReply);
  EXPECT_EQ(s[5], 0x07);
  pty->send(rtuRequest(0x09, 0xFF, 0, 0));  // activate and go at once
  ASSERT_EQ(pty->receive(kRtuWriteReply).size(), kRtuWriteReply);
  pty->send(kReadStatus);
  s = pty->receive(kRtuStatusReply);
  ASSERT_EQ(s.size(), kRtuStatusReply);
  EXPECT_EQ(s[3], 0x11);  // gACT 1, gSTA 1: activation in progress
  EXPECT_EQ(s[5], 0x05);  // action delayed
}

TEST_F(RobotiqEmulatorTest, IgnoresOtherUnitsAndBadFramesOnRtu) {
  start();
  auto pty = openPty(emulator_->rtuDevice());
  pty->send(rtu({0x0A, 0x04, 0x07, 0xD0, 0x00, 0x03}));
  EXPECT_TRUE(pty->receive(kRtuStatusReply, 150ms).empty());
  Bytes bad = kReadStatus;
  bad.back() ^= 0xFF;
  pty->send(bad);
  EXPECT_TRUE(pty->receive(kRtuStatusReply, 150ms).empty());
  pty->send(kReadStatus);
  EXPECT_EQ(pty->receive(kRtuStatusReply).size(), kRtuStatusReply);
  // Outside the register map: exception 0x02.
  pty->send(rtu({0x09, 0x04, 0x00, 0x10, 0x00, 0x01}));
  EXPECT_EQ(pty->receive(5), rtu({0x09, 0x84, 0x02}));
  EXPECT_EQ(emulator_->requestCount(), 2u);
}

TEST_F(RobotiqEmulatorTest, ServesModbusTcpWithExceptionsForOtherUnits) {
  start();
  ASSERT_GT(emulator_->tcpPort(), 0);
  auto tcp = connectTcp(emulator_->tcpPort());
  tcp->send(modbus::mbapFrame(7, 9, Bytes{0x04, 0x07, 0xD0, 0x00, 0x03}));
  EXPECT_EQ(tcp->receive(15), (Bytes{0, 7, 0, 0, 0, 9, 9, 0x04, 0x06, 0, 0, 0, 0, 0, 0}));
  tcp->send(modbus::mbapFrame(8, 3, Bytes{0x04, 0x07, 0xD0, 0x00, 0x03}));
  EXPECT_EQ(tcp->receive(9), (Bytes{0, 8, 0, 0, 0, 3, 3, 0x84, 0x0B}));
  tcp->send(modbus::mbapFrame(9, 9, Bytes{0x2B, 0x0E, 0x01, 0x00}));
  EXPECT_EQ(tcp->receive(9), (Bytes{0, 9, 0, 0, 0, 3, 9, 0xAB, 0x01}));
}

TEST_F(RobotiqEmulatorTest, InjectedDeviceFaultShowsUntilAReset) {
  start();
  auto pty = openPty(emulator_->rtuDevice());
  emulator_->model().setDeviceFault(0x0E);
  pty->send(kReadStatus);
  Bytes s = pty->receive(kRtuStatusReply);
  ASSERT_EQ(s.size(), kRtuStatusReply);
  EXPECT_EQ(s[5], 0x0E);
  pty->send(rtuRequest(0x00, 0, 0, 0));
  ASSERT_EQ(pty->receive(kRtuWriteReply).size(), kRtuWriteReply);
  pty->send(kReadStatus);
  s = pty->receive(kRtuStatusReply);
  ASSERT_EQ(s.size(), kRtuStatusReply);
  EXPECT_EQ(s[5], 0x00);
}

TEST_F(RobotiqEmulatorTest, CorruptsRepliesAsAsked) {
  start();
  auto pty = openPty(emulator_->rtuDevice());
  emulator_->setCorruption(ReplyCorruption::kCorrupted);
  pty->send(kReadStatus);
  Bytes s = pty->receive(kRtuStatusReply);
  ASSERT_EQ(s.size(), kRtuStatusReply);
  EXPECT_FALSE(modbus::crcValid(s));
  emulator_->setCorruption(ReplyCorruption::kWrongUnitId);
  pty->send(kReadStatus);
  s = pty->receive(kRtuStatusReply);
  ASSERT_EQ(s.size(), kRtuStatusReply);
  EXPECT_EQ(s[0], 10);
  EXPECT_TRUE(modbus::crcValid(s));
  emulator_->setCorruption(ReplyCorruption::kTruncated);
  pty->send(kReadStatus);
  EXPECT_EQ(pty->receive(kRtuStatusReply, 150ms).size(), kRtuStatusReply / 2);

  auto tcp = connectTcp(emulator_->tcpPort());
  emulator_->setCorruption(ReplyCorruption::kWrongTransactionId);
  tcp->send(modbus::mbapFrame(41, 9, Bytes{0x04, 0x07, 0xD0, 0x00, 0x03}));
  s = tcp->receive(15);
  ASSERT_EQ(s.size(), 15u);
  EXPECT_EQ(s[1], 42);
  emulator_->setCorruption(ReplyCorruption::kCorrupted);
  tcp->send(modbus::mbapFrame(43, 9, Bytes{0x04, 0x07, 0xD0, 0x00, 0x03}));
  s = tcp->receive(15);
  ASSERT_EQ(s.size(), 15u);
  EXPECT_EQ(s[8], 4);  // a byte count of 4 for 3 registers (6 bytes) of data
}

TEST_F(RobotiqEmulatorTest, SilenceAndDroppedConnections) {
  start();
  auto tcp = connectTcp(emulator_->tcpPort());
  emulator_->setSilent(true);
  tcp->send(modbus::mbapFrame(1, 9, Bytes{0x04, 0x07, 0xD0, 0x00, 0x03}));
  EXPECT_TRUE(tcp->receive(15, 150ms).empty());
  emulator_->setSilent(false);
  emulator_->dropConnections();
  EXPECT_TRUE(tcp->receive(1).empty());  // end of stream
  auto again = connectTcp(emulator_->tcpPort());
  again->send(modbus::mbapFrame(2, 9, Bytes{0x04, 0x07, 0xD0, 0x00, 0x03}));
  EXPECT_EQ(again->receive(15).size(), 15u);
}

TEST_F(RobotiqEmulatorTest, RefusesBadOptions) {
  RobotiqEmulatorOptions o;
  o.unit_id = 0;
  auto e = RobotiqEmulator::start(fake_, o);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("unit_id"), std::string::npos);
}

}  // namespace
}  // namespace rfgrasp::sim
