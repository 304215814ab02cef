#pragma once
// EPCglobal LLRP 1.0.1 framing, the requests this driver sends and the decoders of what a reader
// answers (with the Impinj extensions it needs). Pure: no I/O, no clock, no allocation beyond the
// returned values. Every length read from the wire is checked before use; malformed input gives
// a kParse error naming the message or parameter, never a read out of bounds.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/error.hpp"
#include "core/hw/types.hpp"
#include "drivers/llrp/llrp_constants.hpp"

namespace rfgrasp::drivers::llrp {

using Bytes = std::vector<std::uint8_t>;
using ByteView = std::span<const std::uint8_t>;

/// One whole LLRP message: its type, id and the bytes after the 10-byte header.
struct Message {
  std::uint16_t type = 0;
  std::uint32_t id = 0;
  Bytes body;
};

/// The fixed message header, as decoded from the wire.
struct FrameHeader {
  std::uint8_t version = 0;
  std::uint16_t type = 0;
  std::uint32_t length = 0;  ///< the whole message, header included
  std::uint32_t id = 0;
};

/// Decodes the header at the front of `bytes` (at least kHeaderBytes). kParse when the version is
/// not LLRP 1.0.1/1.1 or the length is below the header or above kMaxMessageBytes.
Expected<FrameHeader> decodeHeader(ByteView bytes);

/// Splits one message off the front of a receive buffer: std::nullopt while more bytes are
/// needed, else the message, with `consumed` set to its length. An error means the stream can no
/// longer be framed (the connection must be dropped).
Expected<std::optional<Message>> takeMessage(ByteView bytes, std::size_t& consumed);

/// Frames `body` as a message of `type` with `id`.
Bytes encodeMessage(std::uint16_t type, std::uint32_t id, ByteView body);

/// One parameter as split from a parameter list; `value` excludes the TV/TLV header.
struct Param {
  std::uint16_t type = 0;
  bool tv = false;
  ByteView value;
};

/// Splits a list of parameters. kParse on a TLV length below its header or past the end of the
/// list, a TV type whose size is unknown, or `depth` above kMaxNestingDepth.
Expected<std::vector<Param>> splitParams(ByteView bytes, int depth);

/// Settings for SET_READER_CONFIG.
struct ReaderConfigRequest {
  std::vector<std::uint16_t> antenna_ids;
  std::uint16_t hop_table_id = 1;
  std::uint16_t power_index = 1;   ///< index into the reader's TransmitPowerLevelTable
  std::uint32_t keepalive_ms = 0;  ///< 0: no keepalives
  std::uint16_t report_every_n_tags = 1;
};

/// Settings for the one ROSpec this driver adds.
struct RoSpecRequest {
  std::uint32_t rospec_id = 1;
  std::vector<std::uint16_t> antenna_ids;
  std::uint32_t duration_ms = 0;  ///< 0: null stop trigger (runs until STOP_ROSPEC)
  std::uint16_t report_every_n_tags = 1;
};

/// GET_READER_CAPABILITIES asking for all capabilities.
Bytes encodeGetReaderCapabilities(std::uint32_t id);
/// The Impinj CUSTOM_MESSAGE IMPINJ_ENABLE_EXTENSIONS.
Bytes encodeImpinjEnableExtensions(std::uint32_t id);
/// SET_READER_CONFIG: factory reset, per-antenna power, keepalive, event notifications, report
/// spec (with the Impinj phase and peak-RSSI selector).
Bytes encodeSetReaderConfig(std::uint32_t id, const ReaderConfigRequest& request);
/// ADD_ROSPEC: a null start trigger (it runs on START_ROSPEC), an AISpec over the antennas with a
/// Gen2 InventoryParameterSpec and the report spec of encodeSetReaderConfig.
Bytes encodeAddRospec(std::uint32_t id, const RoSpecRequest& request);
/// ENABLE/START/STOP/DELETE_ROSPEC (`type`) for `rospec_id` (0 deletes all).
Bytes encodeRospecCommand(std::uint16_t type, std::uint32_t id, std::uint32_t rospec_id);
/// KEEPALIVE_ACK answering the KEEPALIVE with `id`.
Bytes encodeKeepaliveAck(std::uint32_t id);
/// CLOSE_CONNECTION.
Bytes encodeCloseConnection(std::uint32_t id);

/// An LLRPStatus: a code (0 = M_Success) and the reader's description.
struct LlrpStatus {
  std::uint16_t code = 0;
  std::string description;
  [[nodiscard]] bool ok() const { return code == 0; }
};

/// The response type that answers request `type` (CUSTOM_MESSAGE for CUSTOM_MESSAGE).
std::uint16_t responseTypeFor(std::uint16_t type);
/// For a CUSTOM_MESSAGE: its vendor and subtype; kParse when the body is too short.
Expected<std::pair<std::uint32_t, std::uint8_t>> customHeader(const Message& message);
/// The LLRPStatus of a *_RESPONSE or ERROR_MESSAGE (after the vendor header of a custom one).
Expected<LlrpStatus> decodeStatus(const Message& message);
/// Ok for a success status; else kFailedPrecondition naming the message, code and description.
Expected<void> checkResponse(const Message& message);

/// One TransmitPowerLevelTableEntry.
struct PowerLevel {
  std::uint16_t index = 0;
  double power_dbm = 0.0;
};

/// What the driver uses of GET_READER_CAPABILITIES_RESPONSE.
struct ReaderCapabilities {
  std::uint16_t max_antennas = 0;
  std::vector<PowerLevel> power_levels;
  std::uint16_t hop_table_id = 1;
  std::vector<double> channel_hz;  ///< ChannelIndex i (1-based) is channel_hz[i - 1]
};

/// Decodes a successful GET_READER_CAPABILITIES_RESPONSE (checkResponse first).
Expected<ReaderCapabilities> decodeCapabilities(const Message& message);

/// The events of one READER_EVENT_NOTIFICATION this driver acts on.
struct ReaderEvent {
  std::optional<std::uint16_t> connection_attempt;  ///< ConnectionAttemptStatusType
  struct Antenna {
    std::uint16_t id = 0;
    bool connected = false;
  };
  std::optional<Antenna> antenna;
  std::optional<int> buffer_fill_percent;  ///< ReportBufferLevelWarningEvent
  bool buffer_overflow = false;            ///< ReportBufferOverflowErrorEvent
  bool connection_closed = false;          ///< ConnectionCloseEvent
};

/// Decodes READER_EVENT_NOTIFICATION.
Expected<ReaderEvent> decodeReaderEvent(const Message& message);

/// One TagReportData, fields present only when the reader sent them.
struct TagReport {
  std::vector<std::uint8_t> epc;  ///< EPC bytes, MSB first
  std::size_t epc_bits = 0;
  std::optional<std::uint16_t> antenna_id;
  std::optional<std::uint16_t> channel_index;
  std::optional<std::int8_t> peak_rssi_dbm;
  std::optional<std::uint64_t> first_seen_utc_us;
  std::optional<std::uint16_t> impinj_phase;     ///< 0..4095 = one turn
  std::optional<std::int16_t> impinj_rssi_cdbm;  ///< 1/100 dBm
};

/// Decodes RO_ACCESS_REPORT.
Expected<std::vector<TagReport>> decodeRoAccessReport(const Message& message);

/// Why reports were not turned into reads.
struct DropCounts {
  std::size_t non_epc96 = 0;
  std::size_t no_phase = 0;
  std::size_t no_antenna = 0;
  std::size_t unknown_channel = 0;
  [[nodiscard]] std::size_t total() const {
    return non_epc96 + no_phase + no_antenna + unknown_channel;
  }
};

/// Pairs one FirstSeenTimestampUTC with the driver's clock at its receipt: later reader stamps
/// map onto the clock by their difference from it (the reader's and the host's clocks do not
/// drift apart noticeably within a connection).
struct StampReference {
  std::uint64_t utc_us = 0;
  double clock_s = 0.0;
};

/// ImpinjRFPhaseAngle to radians in [0, 2*pi).
double impinjPhaseToRad(std::uint16_t value);

/// Maps a report to a read: frequency from the 1-based channel index into `channel_hz`, phase
/// from the Impinj phase, RSSI from the Impinj peak RSSI else PeakRSSI, and the stamp from
/// FirstSeenTimestampUTC relative to `reference` (else `fallback_stamp_s`). Reports that cannot
/// become a read (not EPC-96, no phase, no antenna, unknown channel) are counted in `drops`.
std::optional<hw::TagRead> toTagRead(const TagReport& report, std::span<const double> channel_hz,
                                     const StampReference& reference, double fallback_stamp_s,
                                     DropCounts& drops);

}  // namespace rfgrasp::drivers::llrp
