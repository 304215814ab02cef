#pragma once
// LLRP 1.0.1 numbers (EPCglobal LLRP standard; the LLRP Toolkit's llrp-1x0-def.xml) and the
// Impinj Octane LLRP extension numbers this driver uses (Impinj's public impinjdef.xml).

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace rfgrasp::drivers::llrp {

inline constexpr int kDefaultPort = 5084;
/// Header version field: 1 is LLRP 1.0.1, 2 is LLRP 1.1 (accepted on receive).
inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::size_t kHeaderBytes = 10;
/// Larger messages are refused as corrupt (a report of thousands of tags stays far below).
inline constexpr std::uint32_t kMaxMessageBytes = 4u << 20;
/// Deepest parameter nesting decoded (the deepest this driver expects is 5).
inline constexpr int kMaxNestingDepth = 8;
inline constexpr std::uint32_t kImpinjVendorId = 25882;

/// Message types.
namespace msg {
inline constexpr std::uint16_t kGetReaderCapabilities = 1;
inline constexpr std::uint16_t kSetReaderConfig = 3;
inline constexpr std::uint16_t kCloseConnectionResponse = 4;
inline constexpr std::uint16_t kGetReaderCapabilitiesResponse = 11;
inline constexpr std::uint16_t kSetReaderConfigResponse = 13;
inline constexpr std::uint16_t kCloseConnection = 14;
inline constexpr std::uint16_t kAddRospec = 20;
inline constexpr std::uint16_t kDeleteRospec = 21;
inline constexpr std::uint16_t kStartRospec = 22;
inline constexpr std::uint16_t kStopRospec = 23;
inline constexpr std::uint16_t kEnableRospec = 24;
inline constexpr std::uint16_t kAddRospecResponse = 30;
inline constexpr std::uint16_t kDeleteRospecResponse = 31;
inline constexpr std::uint16_t kStartRospecResponse = 32;
inline constexpr std::uint16_t kStopRospecResponse = 33;
inline constexpr std::uint16_t kEnableRospecResponse = 34;
inline constexpr std::uint16_t kRoAccessReport = 61;
inline constexpr std::uint16_t kKeepalive = 62;
inline constexpr std::uint16_t kReaderEventNotification = 63;
inline constexpr std::uint16_t kKeepaliveAck = 72;
inline constexpr std::uint16_t kErrorMessage = 100;
inline constexpr std::uint16_t kCustomMessage = 1023;
}  // namespace msg

/// Parameter types: TV (1..127) then TLV.
namespace param {
inline constexpr std::uint16_t kAntennaId = 1;
inline constexpr std::uint16_t kFirstSeenTimestampUtc = 2;
inline constexpr std::uint16_t kPeakRssi = 6;
inline constexpr std::uint16_t kChannelIndex = 7;
inline constexpr std::uint16_t kEpc96 = 13;
inline constexpr std::uint16_t kUtcTimestamp = 128;
inline constexpr std::uint16_t kGeneralDeviceCapabilities = 137;
inline constexpr std::uint16_t kRegulatoryCapabilities = 143;
inline constexpr std::uint16_t kUhfBandCapabilities = 144;
inline constexpr std::uint16_t kTransmitPowerLevelTableEntry = 145;
inline constexpr std::uint16_t kFrequencyInformation = 146;
inline constexpr std::uint16_t kFrequencyHopTable = 147;
inline constexpr std::uint16_t kFixedFrequencyTable = 148;
inline constexpr std::uint16_t kRoSpec = 177;
inline constexpr std::uint16_t kRoBoundarySpec = 178;
inline constexpr std::uint16_t kRoSpecStartTrigger = 179;
inline constexpr std::uint16_t kRoSpecStopTrigger = 182;
inline constexpr std::uint16_t kAiSpec = 183;
inline constexpr std::uint16_t kAiSpecStopTrigger = 184;
inline constexpr std::uint16_t kInventoryParameterSpec = 186;
inline constexpr std::uint16_t kKeepaliveSpec = 220;
inline constexpr std::uint16_t kAntennaConfiguration = 222;
inline constexpr std::uint16_t kRfTransmitter = 224;
inline constexpr std::uint16_t kRoReportSpec = 237;
inline constexpr std::uint16_t kTagReportContentSelector = 238;
inline constexpr std::uint16_t kTagReportData = 240;
inline constexpr std::uint16_t kEpcData = 241;
inline constexpr std::uint16_t kReaderEventNotificationSpec = 244;
inline constexpr std::uint16_t kEventNotificationState = 245;
inline constexpr std::uint16_t kReaderEventNotificationData = 246;
inline constexpr std::uint16_t kReportBufferLevelWarningEvent = 250;
inline constexpr std::uint16_t kReportBufferOverflowErrorEvent = 251;
inline constexpr std::uint16_t kAntennaEvent = 255;
inline constexpr std::uint16_t kConnectionAttemptEvent = 256;
inline constexpr std::uint16_t kConnectionCloseEvent = 257;
inline constexpr std::uint16_t kLlrpStatus = 287;
inline constexpr std::uint16_t kCustom = 1023;
}  // namespace param

/// Impinj custom message and parameter subtypes (vendor kImpinjVendorId).
namespace impinj {
inline constexpr std::uint8_t kEnableExtensions = 21;
inline constexpr std::uint8_t kEnableExtensionsResponse = 22;
inline constexpr std::uint32_t kTagReportContentSelector = 50;
inline constexpr std::uint32_t kEnableRfPhaseAngle = 52;
inline constexpr std::uint32_t kEnablePeakRssi = 53;
inline constexpr std::uint32_t kRfPhaseAngle = 56;
inline constexpr std::uint32_t kPeakRssi = 57;
}  // namespace impinj

/// ConnectionAttemptStatusType values.
namespace connection_status {
inline constexpr std::uint16_t kSuccess = 0;
inline constexpr std::uint16_t kReaderConnectionExists = 1;
inline constexpr std::uint16_t kClientConnectionExists = 2;
inline constexpr std::uint16_t kOtherReason = 3;
inline constexpr std::uint16_t kAnotherConnectionAttempted = 4;
}  // namespace connection_status

/// The name of a message type, for logs and errors ("UNKNOWN" when not one of the above).
std::string_view messageName(std::uint16_t type);
/// The spec's name of an LLRPStatus code (e.g. "M_ParameterError"; "unknown status" otherwise).
std::string_view statusName(std::uint16_t code);
/// A sentence saying why a ConnectionAttemptEvent status refused the connection.
std::string_view connectionStatusText(std::uint16_t status);

}  // namespace rfgrasp::drivers::llrp
