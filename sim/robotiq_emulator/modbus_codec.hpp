#pragma once
// A small Modbus server codec, written from the Modbus application protocol and serial line
// specifications for the protocol emulators: RTU frames (CRC-16/MODBUS), TCP's MBAP header, and
// the function codes a Robotiq gripper answers. Deliberately independent of any driver's code
// and of libmodbus, so that a test of a driver against it checks one reading of the
// specification against another.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace rfgrasp::sim::modbus {

/// Function codes served.
inline constexpr std::uint8_t kReadHoldingRegisters = 0x03;
inline constexpr std::uint8_t kReadInputRegisters = 0x04;
inline constexpr std::uint8_t kWriteSingleRegister = 0x06;
inline constexpr std::uint8_t kWriteMultipleRegisters = 0x10;

/// Exception codes (the reply's function code has bit 7 set, then one of these).
inline constexpr std::uint8_t kIllegalFunction = 0x01;
inline constexpr std::uint8_t kIllegalDataAddress = 0x02;
inline constexpr std::uint8_t kIllegalDataValue = 0x03;
inline constexpr std::uint8_t kGatewayTargetFailed = 0x0B;

/// The protocol's limits on one read (125 registers) and one write (123 registers).
inline constexpr int kMaxReadCount = 125;
inline constexpr int kMaxWriteCount = 123;

/// CRC-16/MODBUS of `bytes`: reflected polynomial 0xA001, initial value 0xFFFF. On the wire the
/// low byte goes first.
std::uint16_t crc16(std::span<const std::uint8_t> bytes);

/// `frame` with its CRC appended, low byte first.
std::vector<std::uint8_t> withCrc(std::vector<std::uint8_t> frame);

/// Whether the last two bytes of `frame` are the CRC of the bytes before them.
bool crcValid(std::span<const std::uint8_t> frame);

/// How long an RTU request frame is (address, PDU, CRC), from its first bytes: std::nullopt
/// when the function code is one whose length this server cannot know (the frame then ends at a
/// silence on the line), 0 when more bytes are needed to tell.
std::optional<std::size_t> rtuRequestLength(std::span<const std::uint8_t> head);

/// Modbus TCP's 7-byte MBAP header.
struct Mbap {
  std::uint16_t transaction_id = 0;
  std::uint16_t protocol_id = 0;  ///< 0 for Modbus
  std::uint16_t length = 0;       ///< bytes that follow the length field: unit id + PDU
  std::uint8_t unit_id = 0;
};
inline constexpr std::size_t kMbapSize = 7;

/// The header at the start of `bytes`; std::nullopt when fewer than 7 bytes.
std::optional<Mbap> parseMbap(std::span<const std::uint8_t> bytes);

/// A TCP frame: the header for `pdu`, then the PDU.
std::vector<std::uint8_t> mbapFrame(std::uint16_t transaction_id, std::uint8_t unit_id,
                                    std::span<const std::uint8_t> pdu,
                                    std::uint16_t protocol_id = 0);

/// The registers a PDU reads and writes. Each call returns 0 or a Modbus exception code.
class RegisterBank {
 public:
  virtual ~RegisterBank() = default;
  /// Fills `out` (already sized to the count) from `address` on; `input` tells function 0x04
  /// (input registers) from 0x03 (holding registers).
  virtual std::uint8_t read(std::uint16_t address, std::span<std::uint16_t> out, bool input) = 0;
  virtual std::uint8_t write(std::uint16_t address, std::span<const std::uint16_t> values) = 0;
};

/// An exception reply PDU for a request with function code `function`.
std::vector<std::uint8_t> exceptionPdu(std::uint8_t function, std::uint8_t code);

/// Serves one request PDU (function code and data) against `bank` and returns the reply PDU:
/// the function's normal reply, or an exception (0x01 for functions other than 0x03, 0x04, 0x06
/// and 0x10; 0x03 for a malformed or out-of-limit request; what the bank says otherwise).
std::vector<std::uint8_t> servePdu(std::span<const std::uint8_t> pdu, RegisterBank& bank);

}  // namespace rfgrasp::sim::modbus
