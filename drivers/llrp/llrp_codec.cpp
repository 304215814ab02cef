#include "drivers/llrp/llrp_codec.hpp"

#include <fmt/format.h>

#include "drivers/llrp/llrp_wire.hpp"

namespace rfgrasp::drivers::llrp {

namespace {

// The size of a TV parameter's value by type (LLRP 1.0.1 and 1.1); 0 where the type is unknown.
std::size_t tvValueBytes(std::uint8_t type) {
  switch (type) {
    case 6:  // PeakRSSI
      return 1;
    case 1:
    case 7:
    case 8:
    case 10:
    case 11:
    case 12:
    case 14:
    case 15:
    case 17:
    case 19:
    case 20:
      return 2;
    case 9:
    case 16:
    case 18:
      return 4;
    case 2:
    case 3:
    case 4:
    case 5:
      return 8;
    case 13:  // EPC-96
      return 12;
    default:
      return 0;
  }
}

void writeEventStates(Writer& w) {
  // Antenna connect/disconnect, buffer fill and reader exceptions; the rest stays off.
  const auto param_at = w.begin(param::kReaderEventNotificationSpec);
  for (std::uint16_t event = 0; event <= 8; ++event) {
    const bool on = event == 3 || event == 4 || event == 8;
    const auto state_at = w.begin(param::kEventNotificationState);
    w.u16(event);
    w.u8(on ? 0x80 : 0x00);
    w.end(state_at);
  }
  w.end(param_at);
}

void writeCustomU16(Writer& w, std::uint32_t subtype, std::uint16_t value) {
  const auto at = w.begin(param::kCustom);
  w.u32(kImpinjVendorId);
  w.u32(subtype);
  w.u16(value);
  w.end(at);
}

void writeReportSpec(Writer& w, std::uint16_t every_n_tags) {
  const auto spec_at = w.begin(param::kRoReportSpec);
  w.u8(1);  // Upon_N_Tags_Or_End_Of_AISpec
  w.u16(every_n_tags);
  const auto selector_at = w.begin(param::kTagReportContentSelector);
  // EnableROSpecID..EnableAccessSpecID from the top bit: AntennaID, ChannelIndex, PeakRSSI and
  // FirstSeenTimestamp only.
  w.u16(0x1000 | 0x0800 | 0x0400 | 0x0200);
  w.end(selector_at);
  const auto impinj_at = w.begin(param::kCustom);
  w.u32(kImpinjVendorId);
  w.u32(impinj::kTagReportContentSelector);
  writeCustomU16(w, impinj::kEnableRfPhaseAngle, 1);  // Enabled
  writeCustomU16(w, impinj::kEnablePeakRssi, 1);      // Enabled
  w.end(impinj_at);
  w.end(spec_at);
}

}  // namespace

Expected<FrameHeader> decodeHeader(ByteView bytes) {
  if (bytes.size() < kHeaderBytes) {
    return fail(ErrorCode::kParse,
                fmt::format("LLRP header needs {} bytes, got {}", kHeaderBytes, bytes.size()));
  }
  FrameHeader h;
  const std::uint16_t word = readU16(bytes, 0);
  h.version = static_cast<std::uint8_t>((word >> 10) & 0x7);
  h.type = word & 0x3FF;
  h.length = readU32(bytes, 2);
  h.id = readU32(bytes, 6);
  if (h.version != 1 && h.version != 2) {
    return fail(ErrorCode::kParse,
                fmt::format("LLRP message {} has version {} (only 1 and 2 are LLRP 1.0.1/1.1)",
                            messageName(h.type), h.version));
  }
  if (h.length < kHeaderBytes || h.length > kMaxMessageBytes) {
    return fail(ErrorCode::kParse,
                fmt::format("LLRP message {} declares length {} (must be {}..{})",
                            messageName(h.type), h.length, kHeaderBytes, kMaxMessageBytes));
  }
  return h;
}

Expected<std::optional<Message>> takeMessage(ByteView bytes, std::size_t& consumed) {
  consumed = 0;
  if (bytes.size() < kHeaderBytes) return std::optional<Message>{};
  auto header = decodeHeader(bytes);
  if (!header) return std::unexpected(header.error());
  if (bytes.size() < header->length) return std::optional<Message>{};
  Message m;
  m.type = header->type;
  m.id = header->id;
  m.body.assign(bytes.begin() + kHeaderBytes, bytes.begin() + header->length);
  consumed = header->length;
  return std::optional<Message>{std::move(m)};
}

Bytes encodeMessage(std::uint16_t type, std::uint32_t id, ByteView body) {
  Writer w;
  w.u16(static_cast<std::uint16_t>((kVersion << 10) | (type & 0x3FF)));
  w.u32(static_cast<std::uint32_t>(kHeaderBytes + body.size()));
  w.u32(id);
  w.bytes(body);
  return std::move(w.out);
}

Expected<std::vector<Param>> splitParams(ByteView bytes, int depth) {
  if (depth > kMaxNestingDepth) {
    return fail(ErrorCode::kParse,
                fmt::format("LLRP parameters nested deeper than {} levels", kMaxNestingDepth));
  }
  std::vector<Param> params;
  std::size_t at = 0;
  while (at < bytes.size()) {
    Param p;
    if ((bytes[at] & 0x80) != 0) {
      p.tv = true;
      p.type = bytes[at] & 0x7F;
      const std::size_t size = tvValueBytes(static_cast<std::uint8_t>(p.type));
      if (size == 0) {
        return fail(
            ErrorCode::kParse,
            fmt::format("LLRP TV parameter type {} at byte {} has no known size", p.type, at));
      }
      if (bytes.size() - at - 1 < size) {
        return fail(ErrorCode::kParse,
                    fmt::format("LLRP TV parameter type {} at byte {} needs {} bytes, {} left",
                                p.type, at, size, bytes.size() - at - 1));
      }
      p.value = bytes.subspan(at + 1, size);
      at += 1 + size;
    } else {
      if (bytes.size() - at < 4) {
        return fail(ErrorCode::kParse,
                    fmt::format("LLRP parameter header at byte {} cut off ({} bytes left)", at,
                                bytes.size() - at));
      }
      p.type = readU16(bytes, at) & 0x3FF;
      const std::size_t length = readU16(bytes, at + 2);
      if (length < 4) {
        return fail(ErrorCode::kParse,
                    fmt::format("LLRP parameter type {} at byte {} declares length {} (below "
                                "its 4-byte header)",
                                p.type, at, length));
      }
      if (length > bytes.size() - at) {
        return fail(ErrorCode::kParse,
                    fmt::format("LLRP parameter type {} at byte {} declares length {}, longer "
                                "than the {} bytes of its enclosing message or parameter",
                                p.type, at, length, bytes.size() - at));
      }
      p.value = bytes.subspan(at + 4, length - 4);
      at += length;
    }
    params.push_back(p);
  }
  return params;
}

Bytes encodeGetReaderCapabilities(std::uint32_t id) {
  const std::uint8_t all = 0;  // RequestedData = All
  return encodeMessage(msg::kGetReaderCapabilities, id, ByteView(&all, 1));
}

Bytes encodeImpinjEnableExtensions(std::uint32_t id) {
  Writer w;
  w.u32(kImpinjVendorId);
  w.u8(impinj::kEnableExtensions);
  w.u32(0);  // reserved
  return encodeMessage(msg::kCustomMessage, id, w.out);
}

Bytes encodeSetReaderConfig(std::uint32_t id, const ReaderConfigRequest& request) {
  Writer w;
  w.u8(0x80);  // ResetToFactoryDefault
  writeEventStates(w);
  for (const std::uint16_t antenna : request.antenna_ids) {
    const auto config_at = w.begin(param::kAntennaConfiguration);
    w.u16(antenna);
    const auto tx_at = w.begin(param::kRfTransmitter);
    w.u16(request.hop_table_id);
    w.u16(1);  // ChannelIndex: ignored while hopping
    w.u16(request.power_index);
    w.end(tx_at);
    w.end(config_at);
  }
  writeReportSpec(w, request.report_every_n_tags);
  const auto keepalive_at = w.begin(param::kKeepaliveSpec);
  w.u8(request.keepalive_ms > 0 ? 1 : 0);  // Periodic or Null
  w.u32(request.keepalive_ms);
  w.end(keepalive_at);
  return encodeMessage(msg::kSetReaderConfig, id, w.out);
}

Bytes encodeAddRospec(std::uint32_t id, const RoSpecRequest& request) {
  Writer w;
  const auto rospec_at = w.begin(param::kRoSpec);
  w.u32(request.rospec_id);
  w.u8(0);  // Priority
  w.u8(0);  // CurrentState: Disabled
  const auto boundary_at = w.begin(param::kRoBoundarySpec);
  const auto start_at = w.begin(param::kRoSpecStartTrigger);
  w.u8(0);  // Null: runs on START_ROSPEC
  w.end(start_at);
  const auto stop_at = w.begin(param::kRoSpecStopTrigger);
  w.u8(request.duration_ms > 0 ? 1 : 0);  // Duration or Null
  w.u32(request.duration_ms);
  w.end(stop_at);
  w.end(boundary_at);
  const auto ai_at = w.begin(param::kAiSpec);
  w.u16(static_cast<std::uint16_t>(request.antenna_ids.size()));
  for (const std::uint16_t antenna : request.antenna_ids) w.u16(antenna);
  const auto ai_stop_at = w.begin(param::kAiSpecStopTrigger);
  w.u8(0);  // Null: the AISpec lasts as long as the ROSpec
  w.u32(0);
  w.end(ai_stop_at);
  const auto inventory_at = w.begin(param::kInventoryParameterSpec);
  w.u16(1);  // InventoryParameterSpecID
  w.u8(1);   // EPCGlobalClass1Gen2
  w.end(inventory_at);
  w.end(ai_at);
  writeReportSpec(w, request.report_every_n_tags);
  w.end(rospec_at);
  return encodeMessage(msg::kAddRospec, id, w.out);
}

Bytes encodeRospecCommand(std::uint16_t type, std::uint32_t id, std::uint32_t rospec_id) {
  Writer w;
  w.u32(rospec_id);
  return encodeMessage(type, id, w.out);
}

Bytes encodeKeepaliveAck(std::uint32_t id) { return encodeMessage(msg::kKeepaliveAck, id, {}); }

Bytes encodeCloseConnection(std::uint32_t id) {
  return encodeMessage(msg::kCloseConnection, id, {});
}

}  // namespace rfgrasp::drivers::llrp
