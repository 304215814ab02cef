#pragma once
// The LLRP 1.0.1 wire format as the reader emulator needs it: the numbers of the messages,
// parameters and status codes it uses, a writer of big-endian messages with nested TLV
// parameters, and a reader of message headers and parameter lists. Written from the EPCglobal
// specification; it shares nothing with the driver under test.
//
// A message: 3 reserved bits, 3-bit version, 10-bit type; uint32 length (the whole message);
// uint32 message id; then the body. A TLV parameter: 6 reserved bits, 10-bit type, uint16
// length (header included). A TV parameter: one set bit, 7-bit type, then a value whose size
// the type fixes. Custom messages and parameters (type 1023) carry a vendor id and a subtype.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "core/common/error.hpp"

namespace rfgrasp::sim::llrp {

using Bytes = std::vector<std::uint8_t>;

inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::size_t kHeaderBytes = 10;
/// Longer client messages are refused as malformed (no client request needs this much).
inline constexpr std::uint32_t kMaxMessageBytes = 1u << 20;
inline constexpr std::uint16_t kCustomType = 1023;
inline constexpr std::uint32_t kImpinjVendorId = 25882;

/// Message types.
namespace msg {
inline constexpr std::uint16_t kGetReaderCapabilities = 1;
inline constexpr std::uint16_t kGetReaderConfig = 2;
inline constexpr std::uint16_t kSetReaderConfig = 3;
inline constexpr std::uint16_t kCloseConnectionResponse = 4;
inline constexpr std::uint16_t kGetReaderCapabilitiesResponse = 11;
inline constexpr std::uint16_t kGetReaderConfigResponse = 12;
inline constexpr std::uint16_t kSetReaderConfigResponse = 13;
inline constexpr std::uint16_t kCloseConnection = 14;
inline constexpr std::uint16_t kAddRoSpec = 20;
inline constexpr std::uint16_t kDeleteRoSpec = 21;
inline constexpr std::uint16_t kStartRoSpec = 22;
inline constexpr std::uint16_t kStopRoSpec = 23;
inline constexpr std::uint16_t kEnableRoSpec = 24;
inline constexpr std::uint16_t kDisableRoSpec = 25;
/// A request's response type is the request's plus this, for the ROSpec messages 20..25.
inline constexpr std::uint16_t kRoSpecResponseOffset = 10;
inline constexpr std::uint16_t kGetReport = 60;
inline constexpr std::uint16_t kRoAccessReport = 61;
inline constexpr std::uint16_t kKeepalive = 62;
inline constexpr std::uint16_t kReaderEventNotification = 63;
inline constexpr std::uint16_t kEnableEventsAndReports = 64;
inline constexpr std::uint16_t kKeepaliveAck = 72;
inline constexpr std::uint16_t kErrorMessage = 100;
inline constexpr std::uint16_t kCustomMessage = kCustomType;
/// Impinj custom message subtypes (vendor kImpinjVendorId).
inline constexpr std::uint8_t kImpinjEnableExtensions = 21;
inline constexpr std::uint8_t kImpinjEnableExtensionsResponse = 22;
}  // namespace msg

/// TLV parameter types.
namespace param {
inline constexpr std::uint16_t kUtcTimestamp = 128;
inline constexpr std::uint16_t kGeneralDeviceCapabilities = 137;
inline constexpr std::uint16_t kReceiveSensitivityTableEntry = 139;
inline constexpr std::uint16_t kPerAntennaAirProtocol = 140;
inline constexpr std::uint16_t kGpioCapabilities = 141;
inline constexpr std::uint16_t kLlrpCapabilities = 142;
inline constexpr std::uint16_t kRegulatoryCapabilities = 143;
inline constexpr std::uint16_t kUhfBandCapabilities = 144;
inline constexpr std::uint16_t kTransmitPowerLevelTableEntry = 145;
inline constexpr std::uint16_t kFrequencyInformation = 146;
inline constexpr std::uint16_t kFrequencyHopTable = 147;
inline constexpr std::uint16_t kRoSpec = 177;
inline constexpr std::uint16_t kRoBoundarySpec = 178;
inline constexpr std::uint16_t kRoSpecStartTrigger = 179;
inline constexpr std::uint16_t kRoSpecStopTrigger = 182;
inline constexpr std::uint16_t kAiSpec = 183;
inline constexpr std::uint16_t kAiSpecStopTrigger = 184;
inline constexpr std::uint16_t kInventoryParameterSpec = 186;
inline constexpr std::uint16_t kKeepaliveSpec = 220;
inline constexpr std::uint16_t kAntennaProperties = 221;
inline constexpr std::uint16_t kAntennaConfiguration = 222;
inline constexpr std::uint16_t kRoReportSpec = 237;
inline constexpr std::uint16_t kTagReportContentSelector = 238;
inline constexpr std::uint16_t kTagReportData = 240;
inline constexpr std::uint16_t kReaderEventNotificationSpec = 244;
inline constexpr std::uint16_t kEventNotificationState = 245;
inline constexpr std::uint16_t kReaderEventNotificationData = 246;
inline constexpr std::uint16_t kRoSpecEvent = 249;
inline constexpr std::uint16_t kReportBufferLevelWarning = 250;
inline constexpr std::uint16_t kReportBufferOverflowErrorEvent = 251;
inline constexpr std::uint16_t kReaderExceptionEvent = 252;
inline constexpr std::uint16_t kAntennaEvent = 255;
inline constexpr std::uint16_t kConnectionAttemptEvent = 256;
inline constexpr std::uint16_t kConnectionCloseEvent = 257;
inline constexpr std::uint16_t kLlrpStatus = 287;
inline constexpr std::uint16_t kFieldError = 288;
inline constexpr std::uint16_t kParameterError = 289;
inline constexpr std::uint16_t kC1g2LlrpCapabilities = 327;
inline constexpr std::uint16_t kUhfC1g2RfModeTable = 328;
inline constexpr std::uint16_t kUhfC1g2RfModeTableEntry = 329;
/// Impinj custom parameter subtypes.
inline constexpr std::uint32_t kImpinjTagReportContentSelector = 50;
inline constexpr std::uint32_t kImpinjEnableRfPhaseAngle = 52;
inline constexpr std::uint32_t kImpinjEnablePeakRssi = 53;
inline constexpr std::uint32_t kImpinjRfPhaseAngle = 56;
inline constexpr std::uint32_t kImpinjPeakRssi = 57;
}  // namespace param

/// TV parameter types (the value sizes are in tvValueBytes).
namespace tv {
inline constexpr std::uint8_t kAntennaId = 1;
inline constexpr std::uint8_t kFirstSeenTimestampUtc = 2;
inline constexpr std::uint8_t kLastSeenTimestampUtc = 4;
inline constexpr std::uint8_t kPeakRssi = 6;
inline constexpr std::uint8_t kChannelIndex = 7;
inline constexpr std::uint8_t kTagSeenCount = 8;
inline constexpr std::uint8_t kRoSpecId = 9;
inline constexpr std::uint8_t kInventoryParameterSpecId = 10;
inline constexpr std::uint8_t kEpc96 = 13;
inline constexpr std::uint8_t kSpecIndex = 14;
}  // namespace tv

/// LLRPStatus codes.
namespace status {
inline constexpr std::uint16_t kSuccess = 0;
inline constexpr std::uint16_t kParameterError = 100;
inline constexpr std::uint16_t kFieldError = 101;
inline constexpr std::uint16_t kUnexpectedParameter = 102;
inline constexpr std::uint16_t kMissingParameter = 103;
inline constexpr std::uint16_t kUnsupportedMessage = 109;
inline constexpr std::uint16_t kUnsupportedVersion = 110;
inline constexpr std::uint16_t kUnsupportedParameter = 111;
inline constexpr std::uint16_t kPFieldError = 201;
inline constexpr std::uint16_t kPMissingParameter = 203;
inline constexpr std::uint16_t kPOverflowParameter = 205;
inline constexpr std::uint16_t kPUnsupportedParameter = 209;
inline constexpr std::uint16_t kAInvalid = 300;
inline constexpr std::uint16_t kAOutOfRange = 301;
inline constexpr std::uint16_t kDeviceError = 401;
}  // namespace status

/// Builds one message. Parameters nest: beginParam returns a mark that endParam closes, which
/// patches the parameter's length; finish() patches the message's length.
class Writer {
 public:
  /// A standard message of `type`.
  Writer(std::uint16_t type, std::uint32_t message_id);
  /// A custom message (type 1023) of a vendor's `subtype`.
  static Writer custom(std::uint32_t vendor_id, std::uint8_t subtype, std::uint32_t message_id);

  void u8(std::uint8_t v);
  void u16(std::uint16_t v);
  void u32(std::uint32_t v);
  void u64(std::uint64_t v);
  void bytes(std::span<const std::uint8_t> b);
  /// A uint16 byte count, then the UTF-8 text.
  void utf8(std::string_view text);
  /// A TV parameter's type octet; its value follows with the plain writers.
  void tv(std::uint8_t type);

  [[nodiscard]] std::size_t beginParam(std::uint16_t type);
  [[nodiscard]] std::size_t beginCustomParam(std::uint32_t vendor_id, std::uint32_t subtype);
  void endParam(std::size_t mark);

  /// The message with its length filled in.
  [[nodiscard]] Bytes finish() &&;

 private:
  Writer() = default;
  Bytes out_;
};

/// A message header as read from the wire.
struct Header {
  std::uint8_t version = 0;
  std::uint16_t type = 0;
  std::uint32_t length = 0;
  std::uint32_t id = 0;
};

/// Reads the first kHeaderBytes of `bytes` (which must hold that many).
Header readHeader(std::span<const std::uint8_t> bytes);

/// One parameter of a list. For a custom parameter, vendor_id and subtype are set and `value`
/// starts after them; for a TV parameter, `value` is its fixed-size value.
struct Param {
  std::uint16_t type = 0;
  bool is_tv = false;
  std::uint32_t vendor_id = 0;
  std::uint32_t subtype = 0;
  std::span<const std::uint8_t> value;
};

/// The size of a TV parameter's value, or 0 for a type this codec does not know.
std::size_t tvValueBytes(std::uint8_t type);

/// Splits a parameter list; kParse when a length runs past the list or is below the header
/// size, or a TV type is unknown (so the rest cannot be framed).
Expected<std::vector<Param>> parseParams(std::span<const std::uint8_t> bytes);

/// Reads big-endian fields in order; reading past the end yields zeros and sets !ok().
class Cursor {
 public:
  explicit Cursor(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  std::uint8_t u8();
  std::uint16_t u16();
  std::uint32_t u32();
  /// What is left after the fields read so far.
  [[nodiscard]] std::span<const std::uint8_t> rest() const;
  [[nodiscard]] bool ok() const { return ok_; }

 private:
  std::uint64_t take(std::size_t n);
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace rfgrasp::sim::llrp
