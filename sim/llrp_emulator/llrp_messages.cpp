#include "sim/llrp_emulator/llrp_messages.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <numbers>

namespace rfgrasp::sim::llrp {

namespace {

// What the emulated reader says it is. The manufacturer is Impinj's IANA number, so that a
// driver that keys Impinj extensions on it finds them; the model number 0 is no real model.
constexpr std::uint32_t kManufacturer = kImpinjVendorId;
constexpr std::uint32_t kModel = 0;
constexpr std::string_view kFirmware = "rfgrasp-llrp-emulator 1.0";
constexpr std::uint16_t kCountryUs = 840;
constexpr std::uint16_t kStandardFccPart15 = 1;
constexpr std::uint8_t kProtocolC1g2 = 1;

Bytes notification(std::uint32_t id, const std::function<void(Writer&)>& event) {
  Writer w(msg::kReaderEventNotification, id);
  const auto data = w.beginParam(param::kReaderEventNotificationData);
  const auto stamp = w.beginParam(param::kUtcTimestamp);
  w.u64(utcNow_us());
  w.endParam(stamp);
  event(w);
  w.endParam(data);
  return std::move(w).finish();
}

void generalDeviceCapabilities(Writer& w, std::span<const int> ports) {
  const auto p = w.beginParam(param::kGeneralDeviceCapabilities);
  w.u16(static_cast<std::uint16_t>(ports.size()));
  w.u16(0x4000);  // CanSetAntennaProperties 0, HasUTCClockCapability 1
  w.u32(kManufacturer);
  w.u32(kModel);
  w.utf8(kFirmware);
  const auto sens = w.beginParam(param::kReceiveSensitivityTableEntry);
  w.u16(1);  // index
  w.u16(0);  // dB relative to the maximum sensitivity
  w.endParam(sens);
  for (const int port : ports) {
    const auto air = w.beginParam(param::kPerAntennaAirProtocol);
    w.u16(static_cast<std::uint16_t>(port));
    w.u16(1);
    w.u8(kProtocolC1g2);
    w.endParam(air);
  }
  const auto gpio = w.beginParam(param::kGpioCapabilities);
  w.u16(0);
  w.u16(0);
  w.endParam(gpio);
  w.endParam(p);
}

void llrpCapabilities(Writer& w) {
  const auto p = w.beginParam(param::kLlrpCapabilities);
  w.u8(0x40);  // CanReportBufferFillWarning only
  w.u8(0);     // MaxPriorityLevelSupported
  w.u16(0);    // ClientRequestOpSpecTimeout
  w.u32(8);    // MaxNumROSpecs
  w.u32(1);    // MaxNumSpecsPerROSpec
  w.u32(1);    // MaxNumInventoryParameterSpecsPerAISpec
  w.u32(0);    // MaxNumAccessSpecs
  w.u32(0);    // MaxNumOpSpecsPerAccessSpec
  w.endParam(p);
}

void regulatoryCapabilities(Writer& w, const LlrpEmulatorOptions& o) {
  const auto p = w.beginParam(param::kRegulatoryCapabilities);
  w.u16(kCountryUs);
  w.u16(kStandardFccPart15);
  const auto band = w.beginParam(param::kUhfBandCapabilities);
  std::uint16_t index = 1;
  for (double dbm = o.min_transmit_power_dbm; dbm <= o.max_transmit_power_dbm + 1e-9;
       dbm += o.transmit_power_step_db) {
    const auto e = w.beginParam(param::kTransmitPowerLevelTableEntry);
    w.u16(index++);
    w.u16(static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(dbm * 100.0))));
    w.endParam(e);
  }
  const auto info = w.beginParam(param::kFrequencyInformation);
  w.u8(0x80);  // Hopping
  const auto hop = w.beginParam(param::kFrequencyHopTable);
  w.u8(1);  // HopTableID
  w.u8(0);
  w.u16(static_cast<std::uint16_t>(o.channel_plan.channel_count));
  for (int i = 0; i < o.channel_plan.channel_count; ++i) {
    const double f_hz = o.channel_plan.first_channel_hz + o.channel_plan.channel_spacing_hz * i;
    w.u32(static_cast<std::uint32_t>(std::lround(f_hz / 1e3)));
  }
  w.endParam(hop);
  w.endParam(info);
  // One Gen2 mode: DR 64/3, FM0, DSB-ASK, multi-interrogator mask, 640 kbps, Tari 6.25 us.
  const auto table = w.beginParam(param::kUhfC1g2RfModeTable);
  const auto mode = w.beginParam(param::kUhfC1g2RfModeTableEntry);
  w.u32(0);    // ModeIdentifier
  w.u8(0xC0);  // DR 64/3, EPC HAG T&C conformance
  w.u8(0);     // FM0
  w.u8(2);     // DSB-ASK
  w.u8(2);     // multi-interrogator spectral mask
  w.u32(640000);
  w.u32(1500);  // PIE ratio x1000
  w.u32(6250);  // Tari min, max (ns), step
  w.u32(6250);
  w.u32(0);
  w.endParam(mode);
  w.endParam(table);
  w.endParam(band);
  w.endParam(p);
}

void c1g2LlrpCapabilities(Writer& w) {
  const auto p = w.beginParam(param::kC1g2LlrpCapabilities);
  w.u8(0);   // no block erase, no block write
  w.u16(0);  // MaxNumSelectFiltersPerQuery
  w.endParam(p);
}

void tagReportData(Writer& w, const PendingRead& p, const ReportSelector& s,
                   const LlrpChannelPlan& plan) {
  const auto& r = p.read;
  const auto trd = w.beginParam(param::kTagReportData);
  w.tv(tv::kEpc96);
  w.bytes(r.epc);
  if (s.rospec_id) {
    w.tv(tv::kRoSpecId);
    w.u32(p.rospec_id);
  }
  if (s.spec_index) {
    w.tv(tv::kSpecIndex);
    w.u16(1);  // the only AISpec
  }
  if (s.inventory_parameter_spec_id) {
    w.tv(tv::kInventoryParameterSpecId);
    w.u16(p.inventory_parameter_spec_id);
  }
  if (s.antenna_id) {
    w.tv(tv::kAntennaId);
    w.u16(static_cast<std::uint16_t>(r.antenna));
  }
  if (s.peak_rssi) {
    w.tv(tv::kPeakRssi);
    const long dbm = std::clamp(std::lround(r.rssi_dbm), -128L, 127L);
    w.u8(static_cast<std::uint8_t>(static_cast<std::int8_t>(dbm)));
  }
  if (s.channel_index) {
    w.tv(tv::kChannelIndex);
    w.u16(channelIndex(plan, r.frequency_hz));
  }
  // The simulated clock passes through: stamp_s in microseconds.
  const auto stamp_us = static_cast<std::uint64_t>(std::llround(std::max(0.0, r.stamp_s) * 1e6));
  if (s.first_seen) {
    w.tv(tv::kFirstSeenTimestampUtc);
    w.u64(stamp_us);
  }
  if (s.last_seen) {
    w.tv(tv::kLastSeenTimestampUtc);
    w.u64(stamp_us);
  }
  if (s.tag_seen_count) {
    w.tv(tv::kTagSeenCount);
    w.u16(1);
  }
  if (s.impinj_phase) {
    const auto c = w.beginCustomParam(kImpinjVendorId, param::kImpinjRfPhaseAngle);
    const long units = std::lround(r.phase_rad * 4096.0 / (2.0 * std::numbers::pi));
    w.u16(static_cast<std::uint16_t>(((units % 4096) + 4096) % 4096));
    w.endParam(c);
  }
  if (s.impinj_peak_rssi) {
    const auto c = w.beginCustomParam(kImpinjVendorId, param::kImpinjPeakRssi);
    const long centi = std::clamp(std::lround(r.rssi_dbm * 100.0), -32768L, 32767L);
    w.u16(static_cast<std::uint16_t>(static_cast<std::int16_t>(centi)));
    w.endParam(c);
  }
  w.endParam(trd);
}

}  // namespace

Status parameterError(std::uint16_t parameter_type, std::uint16_t parameter_error,
                      std::string description, std::uint16_t field_error) {
  Status s{status::kParameterError, std::move(description), parameter_type, parameter_error};
  s.field_error = field_error;
  return s;
}

Status fieldError(std::uint16_t field_num, std::uint16_t field_error, std::string description) {
  Status s{status::kFieldError, std::move(description)};
  s.field_num = field_num;
  s.field_error = field_error;
  return s;
}

std::uint64_t utcNow_us() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

std::uint16_t channelIndex(const LlrpChannelPlan& plan, double frequency_hz) {
  const long i = std::lround((frequency_hz - plan.first_channel_hz) / plan.channel_spacing_hz);
  return static_cast<std::uint16_t>(std::clamp(i, 0L, long{plan.channel_count} - 1) + 1);
}

void writeStatus(Writer& w, const Status& s) {
  const auto p = w.beginParam(param::kLlrpStatus);
  w.u16(s.code);
  w.utf8(s.description);
  auto field = [&] {
    if (s.field_error == 0) return;
    const auto f = w.beginParam(param::kFieldError);
    w.u16(s.field_num);
    w.u16(s.field_error);
    w.endParam(f);
  };
  if (s.parameter_error != 0) {
    const auto pe = w.beginParam(param::kParameterError);
    w.u16(s.parameter_type);
    w.u16(s.parameter_error);
    field();
    w.endParam(pe);
  } else {
    field();
  }
  w.endParam(p);
}

Bytes statusResponse(std::uint16_t type, std::uint32_t id, const Status& s) {
  Writer w(type, id);
  writeStatus(w, s);
  return std::move(w).finish();
}

Bytes impinjExtensionsResponse(std::uint32_t id, const Status& s) {
  Writer w = Writer::custom(kImpinjVendorId, msg::kImpinjEnableExtensionsResponse, id);
  writeStatus(w, s);
  return std::move(w).finish();
}

Bytes errorMessage(std::uint32_t id, const Status& s) {
  return statusResponse(msg::kErrorMessage, id, s);
}

Bytes connectionAttemptEvent(std::uint32_t id, std::uint16_t status) {
  return notification(id, [&](Writer& w) {
    const auto p = w.beginParam(param::kConnectionAttemptEvent);
    w.u16(status);
    w.endParam(p);
  });
}

Bytes connectionCloseEvent(std::uint32_t id) {
  return notification(id,
                      [](Writer& w) { w.endParam(w.beginParam(param::kConnectionCloseEvent)); });
}

Bytes antennaEvent(std::uint32_t id, bool connected, std::uint16_t antenna_id) {
  return notification(id, [&](Writer& w) {
    const auto p = w.beginParam(param::kAntennaEvent);
    w.u8(connected ? 1 : 0);
    w.u16(antenna_id);
    w.endParam(p);
  });
}

Bytes reportBufferLevelWarning(std::uint32_t id, std::uint8_t fill_percent) {
  return notification(id, [&](Writer& w) {
    const auto p = w.beginParam(param::kReportBufferLevelWarning);
    w.u8(fill_percent);
    w.endParam(p);
  });
}

Bytes reportBufferOverflowEvent(std::uint32_t id) {
  return notification(
      id, [](Writer& w) { w.endParam(w.beginParam(param::kReportBufferOverflowErrorEvent)); });
}

Bytes readerExceptionEvent(std::uint32_t id, const std::string& message) {
  return notification(id, [&](Writer& w) {
    const auto p = w.beginParam(param::kReaderExceptionEvent);
    w.utf8(message);
    w.endParam(p);
  });
}

Bytes roSpecEvent(std::uint32_t id, std::uint8_t event_type, std::uint32_t rospec_id) {
  return notification(id, [&](Writer& w) {
    const auto p = w.beginParam(param::kRoSpecEvent);
    w.u8(event_type);
    w.u32(rospec_id);
    w.u32(0);  // PreemptingROSpecID
    w.endParam(p);
  });
}

Bytes keepalive(std::uint32_t id) { return Writer(msg::kKeepalive, id).finish(); }

Bytes capabilitiesResponse(std::uint32_t id, std::uint8_t requested, std::span<const int> ports,
                           const LlrpEmulatorOptions& options) {
  Writer w(msg::kGetReaderCapabilitiesResponse, id);
  writeStatus(w, Status{});
  if (requested == 0 || requested == 1) generalDeviceCapabilities(w, ports);
  if (requested == 0 || requested == 2) llrpCapabilities(w);
  if (requested == 0 || requested == 3) regulatoryCapabilities(w, options);
  if (requested == 0 || requested == 4) c1g2LlrpCapabilities(w);
  return std::move(w).finish();
}

Bytes readerConfigResponse(std::uint32_t id, std::span<const int> ports,
                           const std::vector<bool>& connected) {
  Writer w(msg::kGetReaderConfigResponse, id);
  writeStatus(w, Status{});
  for (std::size_t i = 0; i < ports.size(); ++i) {
    const auto p = w.beginParam(param::kAntennaProperties);
    w.u8(connected[i] ? 0x80 : 0x00);
    w.u16(static_cast<std::uint16_t>(ports[i]));
    w.u16(0);  // AntennaGain
    w.endParam(p);
  }
  return std::move(w).finish();
}

Bytes roAccessReport(std::uint32_t id, std::span<const PendingRead> reads,
                     const ReportSelector& selector, const LlrpChannelPlan& plan) {
  Writer w(msg::kRoAccessReport, id);
  for (const auto& r : reads) tagReportData(w, r, selector, plan);
  return std::move(w).finish();
}

Bytes malformedReport(std::uint32_t id) {
  Writer w(msg::kRoAccessReport, id);
  const auto trd = w.beginParam(param::kTagReportData);
  w.tv(tv::kEpc96);
  w.bytes(hw::Epc{});
  w.endParam(trd);
  Bytes out = std::move(w).finish();
  out[kHeaderBytes + 3] = static_cast<std::uint8_t>(out[kHeaderBytes + 3] + 40);  // overrun
  return out;
}

}  // namespace rfgrasp::sim::llrp
