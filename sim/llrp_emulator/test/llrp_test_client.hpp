#pragma once
// A raw LLRP client for the emulator's tests. It does its own byte handling (not the
// emulator's codec), so that the two check each other against the specification.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace rfgrasp::sim::llrp_test {

using Bytes = std::vector<std::uint8_t>;

/// One parameter: for TV ones `value` is the fixed-size value; for custom ones (type 1023)
/// vendor and subtype are split off.
struct RawParam {
  std::uint16_t type = 0;
  bool tv = false;
  std::uint32_t vendor = 0, subtype = 0;
  Bytes value;
};

/// A received message; for a custom message `body` starts after vendor and subtype.
struct RawMessage {
  std::uint8_t version = 0;
  std::uint16_t type = 0;
  std::uint32_t id = 0;
  std::uint32_t vendor = 0;
  std::uint8_t subtype = 0;
  Bytes body;
};

/// A TCP connection to 127.0.0.1:port.
class TestClient {
 public:
  /// Connects; nullptr when the connection fails.
  static std::unique_ptr<TestClient> connect(int port);
  ~TestClient();
  TestClient(const TestClient&) = delete;
  TestClient& operator=(const TestClient&) = delete;

  bool sendRaw(const Bytes& bytes);
  /// A version-1 message of `type` with `body`.
  bool send(std::uint16_t type, std::uint32_t id, const Bytes& body = {});
  /// The next message, waiting up to `timeout_s`; nullopt on timeout or a closed stream.
  std::optional<RawMessage> receive(double timeout_s = 2.0);
  /// The next message of `type`, skipping others (keepalives, events), up to `timeout_s`.
  std::optional<RawMessage> receiveType(std::uint16_t type, double timeout_s = 2.0);
  /// Whether the peer closed the connection within `timeout_s` (messages before are skipped).
  bool closedByPeer(double timeout_s = 2.0);

 private:
  explicit TestClient(int fd) : fd_(fd) {}
  bool fill(std::size_t n, double deadline_s);
  int fd_ = -1;
  Bytes buf_;
  bool eof_ = false;
};

// Building.
void be8(Bytes& b, std::uint8_t v);
void be16(Bytes& b, std::uint16_t v);
void be32(Bytes& b, std::uint32_t v);
/// A TLV parameter of `type` around `value`.
Bytes tlv(std::uint16_t type, const Bytes& value);
/// A custom parameter (type 1023) of a vendor's subtype around `value`.
Bytes customParam(std::uint32_t vendor, std::uint32_t subtype, const Bytes& value);
Bytes cat(std::initializer_list<Bytes> parts);

// Reading.
std::uint16_t rd16(std::span<const std::uint8_t> b, std::size_t at);
std::uint32_t rd32(std::span<const std::uint8_t> b, std::size_t at);
std::uint64_t rd64(std::span<const std::uint8_t> b, std::size_t at);
/// The parameters in `bytes` (stops at the first one that does not fit; `ok` tells).
std::vector<RawParam> params(std::span<const std::uint8_t> bytes, bool* ok = nullptr);
/// The first parameter of `type` (and subtype, for custom ones), if any.
const RawParam* find(const std::vector<RawParam>& ps, std::uint16_t type,
                     std::uint32_t subtype = 0);
/// The StatusCode of the LLRPStatus that leads a response's body (0xFFFF when absent).
std::uint16_t statusCode(const RawMessage& m);

}  // namespace rfgrasp::sim::llrp_test
