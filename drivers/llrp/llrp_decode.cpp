// Decoders of what a reader sends, and the mapping of tag reports to hw::TagRead.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "drivers/llrp/llrp_codec.hpp"
#include "drivers/llrp/llrp_wire.hpp"

namespace rfgrasp::drivers::llrp {

namespace {

std::unexpected<Error> tooShort(std::string_view what, std::size_t need, std::size_t have) {
  return fail(ErrorCode::kParse, fmt::format("LLRP {} needs {} bytes, has {}", what, need, have));
}

// The parameters of a message body (after the vendor header of a CUSTOM_MESSAGE).
Expected<std::vector<Param>> messageParams(const Message& m) {
  ByteView body(m.body);
  if (m.type == msg::kCustomMessage) {
    if (body.size() < 5) return tooShort("CUSTOM_MESSAGE vendor header", 5, body.size());
    body = body.subspan(5);
  }
  auto params = splitParams(body, 0);
  if (!params) return std::unexpected(params.error().withContext(messageName(m.type)));
  return params;
}

// Frequencies (u32v, kHz) at `at` of a hop or fixed table, in Hz.
Expected<std::vector<double>> frequencyList(ByteView v, std::size_t at, std::string_view what) {
  if (v.size() < at + 2) return tooShort(what, at + 2, v.size());
  const std::size_t count = readU16(v, at);
  if (v.size() - at - 2 < count * 4) {
    return fail(ErrorCode::kParse, fmt::format("LLRP {} lists {} frequencies in {} bytes", what,
                                               count, v.size() - at - 2));
  }
  std::vector<double> hz;
  for (std::size_t i = 0; i < count; ++i) hz.push_back(readU32(v, at + 2 + 4 * i) * 1e3);
  return hz;
}

Expected<void> decodeUhfBand(ByteView value, ReaderCapabilities& caps) {
  auto params = splitParams(value, 2);
  if (!params) return std::unexpected(params.error());
  for (const Param& p : *params) {
    if (p.type == param::kTransmitPowerLevelTableEntry) {
      if (p.value.size() < 4) return tooShort("TransmitPowerLevelTableEntry", 4, p.value.size());
      const auto cdbm = static_cast<std::int16_t>(readU16(p.value, 2));
      caps.power_levels.push_back({readU16(p.value, 0), cdbm / 100.0});
    } else if (p.type == param::kFrequencyInformation) {
      if (p.value.empty()) return tooShort("FrequencyInformation", 1, 0);
      auto tables = splitParams(p.value.subspan(1), 3);
      if (!tables) return std::unexpected(tables.error());
      std::vector<double> fixed_hz;
      for (const Param& t : *tables) {
        if (t.type == param::kFrequencyHopTable && caps.channel_hz.empty()) {
          auto hz = frequencyList(t.value, 2, "FrequencyHopTable");
          if (!hz) return std::unexpected(hz.error());
          caps.hop_table_id = t.value[0];
          caps.channel_hz = std::move(*hz);
        } else if (t.type == param::kFixedFrequencyTable) {
          auto hz = frequencyList(t.value, 0, "FixedFrequencyTable");
          if (!hz) return std::unexpected(hz.error());
          fixed_hz = std::move(*hz);
        }
      }
      if (caps.channel_hz.empty()) caps.channel_hz = std::move(fixed_hz);
    }
  }
  return {};
}

Expected<void> decodeCustomInReport(ByteView v, TagReport& report) {
  if (v.size() < 8) return tooShort("Custom parameter header", 8, v.size());
  if (readU32(v, 0) != kImpinjVendorId) return {};  // another vendor's: not ours to read
  const std::uint32_t subtype = readU32(v, 4);
  if (subtype == impinj::kRfPhaseAngle) {
    if (v.size() < 10) return tooShort("ImpinjRFPhaseAngle", 10, v.size());
    report.impinj_phase = readU16(v, 8);
  } else if (subtype == impinj::kPeakRssi) {
    if (v.size() < 10) return tooShort("ImpinjPeakRSSI", 10, v.size());
    report.impinj_rssi_cdbm = static_cast<std::int16_t>(readU16(v, 8));
  }
  return {};
}

Expected<TagReport> decodeTagReportData(ByteView value) {
  auto params = splitParams(value, 1);
  if (!params) return std::unexpected(params.error().withContext("TagReportData"));
  TagReport r;
  bool has_epc = false;
  for (const Param& p : *params) {
    if (p.tv) {
      switch (p.type) {
        case param::kEpc96:
          r.epc.assign(p.value.begin(), p.value.end());
          r.epc_bits = 96;
          has_epc = true;
          break;
        case param::kAntennaId:
          r.antenna_id = readU16(p.value, 0);
          break;
        case param::kChannelIndex:
          r.channel_index = readU16(p.value, 0);
          break;
        case param::kPeakRssi:
          r.peak_rssi_dbm = static_cast<std::int8_t>(p.value[0]);
          break;
        case param::kFirstSeenTimestampUtc:
          r.first_seen_utc_us = readU64(p.value, 0);
          break;
        default:
          break;
      }
    } else if (p.type == param::kEpcData) {
      if (p.value.size() < 2) return tooShort("EPCData", 2, p.value.size());
      const std::size_t bits = readU16(p.value, 0);
      const std::size_t bytes = (bits + 7) / 8;
      if (p.value.size() - 2 < bytes) {
        return fail(ErrorCode::kParse, fmt::format("LLRP EPCData of {} bits has only {} bytes",
                                                   bits, p.value.size() - 2));
      }
      r.epc.assign(p.value.begin() + 2, p.value.begin() + 2 + static_cast<std::ptrdiff_t>(bytes));
      r.epc_bits = bits;
      has_epc = true;
    } else if (p.type == param::kCustom) {
      if (auto ok = decodeCustomInReport(p.value, r); !ok) return std::unexpected(ok.error());
    }
  }
  if (!has_epc) return fail(ErrorCode::kParse, "LLRP TagReportData carries no EPC parameter");
  return r;
}

}  // namespace

std::uint16_t responseTypeFor(std::uint16_t type) {
  if (type == msg::kCustomMessage) return msg::kCustomMessage;
  if (type == msg::kCloseConnection) return msg::kCloseConnectionResponse;
  return static_cast<std::uint16_t>(type + 10);  // the spec numbers each response 10 above
}

Expected<std::pair<std::uint32_t, std::uint8_t>> customHeader(const Message& message) {
  if (message.body.size() < 5) return tooShort("CUSTOM_MESSAGE header", 5, message.body.size());
  return std::pair{readU32(message.body, 0), message.body[4]};
}

Expected<LlrpStatus> decodeStatus(const Message& message) {
  auto params = messageParams(message);
  if (!params) return std::unexpected(params.error());
  for (const Param& p : *params) {
    if (p.type != param::kLlrpStatus || p.tv) continue;
    if (p.value.size() < 4) return tooShort("LLRPStatus", 4, p.value.size());
    LlrpStatus s;
    s.code = readU16(p.value, 0);
    const std::size_t chars = readU16(p.value, 2);
    if (p.value.size() - 4 < chars) {
      return fail(ErrorCode::kParse,
                  fmt::format("LLRP {}: LLRPStatus description of {} bytes has only {}",
                              messageName(message.type), chars, p.value.size() - 4));
    }
    s.description.assign(p.value.begin() + 4, p.value.begin() + 4 + static_cast<long>(chars));
    return s;
  }
  return fail(ErrorCode::kParse,
              fmt::format("LLRP {} carries no LLRPStatus", messageName(message.type)));
}

Expected<void> checkResponse(const Message& message) {
  auto status = decodeStatus(message);
  if (!status) return std::unexpected(status.error());
  if (status->ok()) return {};
  std::string name(messageName(message.type));
  if (auto custom = customHeader(message); custom && custom->first == kImpinjVendorId &&
                                           custom->second == impinj::kEnableExtensionsResponse) {
    name = "IMPINJ_ENABLE_EXTENSIONS_RESPONSE";
  }
  return fail(ErrorCode::kFailedPrecondition,
              fmt::format("the reader answered {} with status {} ({}): {}", name,
                          statusName(status->code), status->code,
                          status->description.empty() ? "no description" : status->description));
}

Expected<ReaderCapabilities> decodeCapabilities(const Message& message) {
  auto params = messageParams(message);
  if (!params) return std::unexpected(params.error());
  ReaderCapabilities caps;
  for (const Param& p : *params) {
    if (p.type == param::kGeneralDeviceCapabilities) {
      if (p.value.size() < 2) return tooShort("GeneralDeviceCapabilities", 2, p.value.size());
      caps.max_antennas = readU16(p.value, 0);
    } else if (p.type == param::kRegulatoryCapabilities) {
      if (p.value.size() < 4) return tooShort("RegulatoryCapabilities", 4, p.value.size());
      auto inner = splitParams(p.value.subspan(4), 1);
      if (!inner) return std::unexpected(inner.error());
      for (const Param& band : *inner) {
        if (band.type != param::kUhfBandCapabilities) continue;
        if (auto ok = decodeUhfBand(band.value, caps); !ok) {
          return std::unexpected(ok.error().withContext("GET_READER_CAPABILITIES_RESPONSE"));
        }
      }
    }
  }
  return caps;
}

Expected<ReaderEvent> decodeReaderEvent(const Message& message) {
  auto params = messageParams(message);
  if (!params) return std::unexpected(params.error());
  ReaderEvent event;
  for (const Param& p : *params) {
    if (p.type != param::kReaderEventNotificationData) continue;
    auto inner = splitParams(p.value, 1);
    if (!inner) return std::unexpected(inner.error().withContext("ReaderEventNotificationData"));
    for (const Param& e : *inner) {
      if (e.type == param::kConnectionAttemptEvent) {
        if (e.value.size() < 2) return tooShort("ConnectionAttemptEvent", 2, e.value.size());
        event.connection_attempt = readU16(e.value, 0);
      } else if (e.type == param::kAntennaEvent) {
        if (e.value.size() < 3) return tooShort("AntennaEvent", 3, e.value.size());
        event.antenna = ReaderEvent::Antenna{readU16(e.value, 1), e.value[0] == 1};
      } else if (e.type == param::kReportBufferLevelWarningEvent) {
        if (e.value.empty()) return tooShort("ReportBufferLevelWarningEvent", 1, 0);
        event.buffer_fill_percent = e.value[0];
      } else if (e.type == param::kReportBufferOverflowErrorEvent) {
        event.buffer_overflow = true;
      } else if (e.type == param::kConnectionCloseEvent) {
        event.connection_closed = true;
      }
    }
  }
  return event;
}

Expected<std::vector<TagReport>> decodeRoAccessReport(const Message& message) {
  auto params = messageParams(message);
  if (!params) return std::unexpected(params.error());
  std::vector<TagReport> reports;
  for (const Param& p : *params) {
    if (p.type != param::kTagReportData || p.tv) continue;
    auto report = decodeTagReportData(p.value);
    if (!report) return std::unexpected(report.error().withContext("RO_ACCESS_REPORT"));
    reports.push_back(std::move(*report));
  }
  return reports;
}

double impinjPhaseToRad(std::uint16_t value) {
  return (value % 4096) * (2.0 * std::numbers::pi / 4096.0);
}

std::optional<hw::TagRead> toTagRead(const TagReport& report, std::span<const double> channel_hz,
                                     const StampReference& reference, double fallback_stamp_s,
                                     DropCounts& drops) {
  if (report.epc_bits != 96 || report.epc.size() != 12) {
    ++drops.non_epc96;
    return std::nullopt;
  }
  if (!report.antenna_id) {
    ++drops.no_antenna;
    return std::nullopt;
  }
  if (!report.channel_index || *report.channel_index == 0 ||
      *report.channel_index > channel_hz.size()) {
    ++drops.unknown_channel;
    return std::nullopt;
  }
  if (!report.impinj_phase) {
    ++drops.no_phase;
    return std::nullopt;
  }
  hw::TagRead read;
  std::copy(report.epc.begin(), report.epc.end(), read.epc.begin());
  read.antenna = *report.antenna_id;
  read.frequency_hz = channel_hz[*report.channel_index - 1];
  read.phase_rad = impinjPhaseToRad(*report.impinj_phase);
  if (report.impinj_rssi_cdbm) {
    read.rssi_dbm = *report.impinj_rssi_cdbm / 100.0;
  } else if (report.peak_rssi_dbm) {
    read.rssi_dbm = *report.peak_rssi_dbm;
  }
  if (report.first_seen_utc_us) {
    const auto since_us = static_cast<std::int64_t>(*report.first_seen_utc_us - reference.utc_us);
    read.stamp_s = reference.clock_s + static_cast<double>(since_us) * 1e-6;
  } else {
    read.stamp_s = fallback_stamp_s;
  }
  return read;
}

}  // namespace rfgrasp::drivers::llrp
