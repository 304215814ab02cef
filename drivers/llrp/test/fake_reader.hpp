#pragma once
// A scripted fake LLRP reader for the driver tests: a TCP server on an ephemeral loopback port
// that accepts one connection at a time, announces it, answers the setup requests and, on each
// START_ROSPEC, runs the test's cycle hook. Minimal on purpose: the protocol emulator is separate
// test equipment.

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "drivers/llrp/test/llrp_bytes.hpp"

namespace rfgrasp::drivers::llrp::testing {

/// What a cycle hook may do on the reader side of the connection.
struct FakeSession {
  int fd = -1;
  /// Sends raw bytes to the driver.
  void send(const B& bytes) const;
};

/// The fake's behaviour.
struct FakeScript {
  unsigned connection_status = 0;  ///< ConnectionAttemptEvent status sent on accept
  unsigned antennas = 4;           ///< MaxNumberOfAntennaSupported
  unsigned set_config_status = 0;  ///< LLRPStatus code answering SET_READER_CONFIG
  std::string set_config_text;
  /// Called after each START_ROSPEC_RESPONSE with the connection and cycle count (0-based,
  /// over all connections); returns false to drop the connection.
  std::function<bool(const FakeSession&, int cycle)> on_start;
};

/// The server; stops and joins on destruction.
class FakeReader {
 public:
  explicit FakeReader(FakeScript script);
  ~FakeReader();
  [[nodiscard]] int port() const { return port_; }
  /// Message types received, in order, over all connections.
  [[nodiscard]] std::vector<unsigned> received() const;
  [[nodiscard]] int connections() const { return connections_.load(); }

 private:
  void serve();
  void session(int fd);
  FakeScript script_;
  int listen_fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<int> connections_{0};
  std::atomic<int> cycles_{0};
  mutable std::mutex mutex_;
  std::vector<unsigned> received_;
  std::thread thread_;
};

}  // namespace rfgrasp::drivers::llrp::testing
