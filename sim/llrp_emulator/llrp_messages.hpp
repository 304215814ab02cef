#pragma once
// The messages the emulated reader sends, built with the wire codec (llrp_wire.hpp).

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/hw/types.hpp"
#include "sim/llrp_emulator/llrp_emulator.hpp"
#include "sim/llrp_emulator/llrp_wire.hpp"

namespace rfgrasp::sim::llrp {

/// An LLRPStatus: a code and a description, optionally naming the parameter (ParameterError)
/// and the field (FieldError, inside the ParameterError when both are set) at fault.
struct Status {
  std::uint16_t code = status::kSuccess;
  std::string description;
  std::uint16_t parameter_type = 0;
  std::uint16_t parameter_error = 0;  ///< 0: no ParameterError
  std::uint16_t field_num = 0;
  std::uint16_t field_error = 0;  ///< 0: no FieldError

  [[nodiscard]] bool ok() const { return code == status::kSuccess; }
};

/// A failure in a parameter: M_ParameterError with a ParameterError, and a FieldError when
/// `field_error` is non-zero.
Status parameterError(std::uint16_t parameter_type, std::uint16_t parameter_error,
                      std::string description, std::uint16_t field_error = 0);
/// A failure in a message field: M_FieldError with a FieldError.
Status fieldError(std::uint16_t field_num, std::uint16_t field_error, std::string description);

/// Which fields each TagReportData carries (the EPC always).
struct ReportSelector {
  bool rospec_id = false;
  bool spec_index = false;
  bool inventory_parameter_spec_id = false;
  bool antenna_id = true;
  bool channel_index = false;
  bool peak_rssi = true;
  bool first_seen = true;
  bool last_seen = false;
  bool tag_seen_count = false;
  bool impinj_phase = false;      ///< ImpinjRFPhaseAngle
  bool impinj_peak_rssi = false;  ///< ImpinjPeakRSSI
};

/// A read waiting to be reported, with the spec it came from.
struct PendingRead {
  hw::TagRead read;
  std::uint32_t rospec_id = 0;
  std::uint16_t inventory_parameter_spec_id = 0;
};

/// Microseconds since the Unix epoch, now.
std::uint64_t utcNow_us();

/// The 1-based hop table index of the channel nearest `frequency_hz`, clamped to the plan.
std::uint16_t channelIndex(const LlrpChannelPlan& plan, double frequency_hz);

void writeStatus(Writer& w, const Status& s);
/// A response that holds only an LLRPStatus.
Bytes statusResponse(std::uint16_t type, std::uint32_t id, const Status& s);
/// IMPINJ_ENABLE_EXTENSIONS_RESPONSE.
Bytes impinjExtensionsResponse(std::uint32_t id, const Status& s);
Bytes errorMessage(std::uint32_t id, const Status& s);

// READER_EVENT_NOTIFICATIONs, each with a UTCTimestamp and one event.
Bytes connectionAttemptEvent(std::uint32_t id, std::uint16_t status);
Bytes connectionCloseEvent(std::uint32_t id);
Bytes antennaEvent(std::uint32_t id, bool connected, std::uint16_t antenna_id);
Bytes reportBufferLevelWarning(std::uint32_t id, std::uint8_t fill_percent);
Bytes reportBufferOverflowEvent(std::uint32_t id);
Bytes readerExceptionEvent(std::uint32_t id, const std::string& message);
/// event_type: 0 start, 1 end.
Bytes roSpecEvent(std::uint32_t id, std::uint8_t event_type, std::uint32_t rospec_id);

Bytes keepalive(std::uint32_t id);

/// GET_READER_CAPABILITIES_RESPONSE for `requested` (0 all, 1 general device, 2 LLRP,
/// 3 regulatory, 4 air protocol LLRP capabilities).
Bytes capabilitiesResponse(std::uint32_t id, std::uint8_t requested, std::span<const int> ports,
                           const LlrpEmulatorOptions& options);
/// GET_READER_CONFIG_RESPONSE with AntennaProperties (connected or not) of each port.
Bytes readerConfigResponse(std::uint32_t id, std::span<const int> ports,
                           const std::vector<bool>& connected);

Bytes roAccessReport(std::uint32_t id, std::span<const PendingRead> reads,
                     const ReportSelector& selector, const LlrpChannelPlan& plan);
/// An RO_ACCESS_REPORT whose TagReportData's length runs past the end of the message.
Bytes malformedReport(std::uint32_t id);

}  // namespace rfgrasp::sim::llrp
