#include "sim/llrp_emulator/llrp_specs.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace rfgrasp::sim::llrp {

namespace {

constexpr std::uint8_t kProtocolC1g2 = 1;

std::unexpected<Status> missing(std::uint16_t type, std::string what) {
  return std::unexpected(parameterError(type, status::kPMissingParameter, std::move(what)));
}

std::unexpected<Status> badField(std::uint16_t type, std::string what) {
  return std::unexpected(
      parameterError(type, status::kPFieldError, std::move(what), status::kAOutOfRange));
}

std::unexpected<Status> truncated(std::uint16_t type) {
  return std::unexpected(
      parameterError(type, status::kPFieldError, fmt::format("parameter {} is too short", type)));
}

// The ImpinjTagReportContentSelector's switches.
std::optional<Status> parseImpinjSelector(std::span<const std::uint8_t> value,
                                          ReportSelector& selector) {
  auto params = paramsOf(value);
  if (!params) return params.error();
  for (const Param& p : *params) {
    if (p.type != kCustomType || p.vendor_id != kImpinjVendorId) continue;
    Cursor c(p.value);
    const bool enabled = c.u16() == 1;
    if (!c.ok()) return truncated(kCustomType).error();
    if (p.subtype == param::kImpinjEnableRfPhaseAngle) selector.impinj_phase = enabled;
    if (p.subtype == param::kImpinjEnablePeakRssi) selector.impinj_peak_rssi = enabled;
  }
  return std::nullopt;
}

// The AISpec's antennas, stop trigger and inventory parameter spec.
std::optional<Status> parseAiSpec(std::span<const std::uint8_t> value, const ParseContext& ctx,
                                  RoSpec& spec) {
  Cursor c(value);
  const std::uint16_t count = c.u16();
  std::vector<int> ids;
  for (std::uint16_t i = 0; i < count; ++i) ids.push_back(c.u16());
  if (!c.ok()) return truncated(param::kAiSpec).error();
  for (const int id : ids) {
    if (auto bad = checkAntennaId(static_cast<std::uint16_t>(id), param::kAiSpec, ctx)) return bad;
  }
  if (ids.empty()) return missing(param::kAiSpec, "AISpec names no antenna").error();
  if (std::ranges::find(ids, 0) == ids.end()) spec.antennas = ids;
  auto params = paramsOf(c.rest());
  if (!params) return params.error();
  bool stop = false, inventory = false;
  for (const Param& p : *params) {
    if (p.type == param::kAiSpecStopTrigger) {
      Cursor t(p.value);
      const std::uint8_t type = t.u8();
      const std::uint32_t duration_ms = t.u32();
      if (!t.ok()) return truncated(p.type).error();
      if (type > 1) {
        return badField(p.type, fmt::format("AISpec stop trigger {} is not supported (null or "
                                            "duration only)",
                                            type))
            .error();
      }
      spec.ai_duration_s = type == 1 ? duration_ms / 1000.0 : 0.0;
      if (type == 1 && duration_ms == 0) {
        return badField(p.type, "AISpec duration trigger of 0 ms").error();
      }
      stop = true;
    } else if (p.type == param::kInventoryParameterSpec) {
      if (inventory) {
        return parameterError(p.type, status::kPOverflowParameter,
                              "one InventoryParameterSpec per AISpec is supported");
      }
      Cursor ip(p.value);
      spec.inventory_parameter_spec_id = ip.u16();
      const std::uint8_t protocol = ip.u8();
      if (!ip.ok()) return truncated(p.type).error();
      if (protocol != kProtocolC1g2) {
        return badField(p.type,
                        fmt::format("air protocol {} is not EPCGlobalClass1Gen2 (1)", protocol))
            .error();
      }
      auto configs = paramsOf(ip.rest());
      if (!configs) return configs.error();
      for (const Param& a : *configs) {
        if (a.type == param::kAntennaConfiguration) {
          Cursor ac(a.value);
          const std::uint16_t id = ac.u16();
          if (!ac.ok()) return truncated(a.type).error();
          if (auto bad = checkAntennaId(id, a.type, ctx)) return bad;
        } else if (a.type == kCustomType) {
          if (auto bad = checkIgnoredCustom(a, ctx)) return bad;
        }
      }
      inventory = true;
    } else if (p.type == kCustomType) {
      if (auto bad = checkIgnoredCustom(p, ctx)) return bad;
    }
  }
  if (!stop) return missing(param::kAiSpecStopTrigger, "AISpec has no AISpecStopTrigger").error();
  if (!inventory) {
    return missing(param::kInventoryParameterSpec, "AISpec has no InventoryParameterSpec").error();
  }
  return std::nullopt;
}

std::optional<Status> parseBoundary(std::span<const std::uint8_t> value, RoSpec& spec) {
  auto params = paramsOf(value);
  if (!params) return params.error();
  bool start = false, stop = false;
  for (const Param& p : *params) {
    Cursor c(p.value);
    if (p.type == param::kRoSpecStartTrigger) {
      const std::uint8_t type = c.u8();
      if (!c.ok()) return truncated(p.type).error();
      if (type > 1) {
        return badField(p.type, fmt::format("ROSpec start trigger {} is not supported (null or "
                                            "immediate only)",
                                            type))
            .error();
      }
      spec.start_immediate = type == 1;
      start = true;
    } else if (p.type == param::kRoSpecStopTrigger) {
      const std::uint8_t type = c.u8();
      const std::uint32_t duration_ms = c.u32();
      if (!c.ok()) return truncated(p.type).error();
      if (type > 1) {
        return badField(p.type, fmt::format("ROSpec stop trigger {} is not supported (null or "
                                            "duration only)",
                                            type))
            .error();
      }
      if (type == 1 && duration_ms == 0) {
        return badField(p.type, "ROSpec duration trigger of 0 ms").error();
      }
      spec.duration_s = type == 1 ? duration_ms / 1000.0 : 0.0;
      stop = true;
    }
  }
  if (!start) return missing(param::kRoSpecStartTrigger, "no ROSpecStartTrigger").error();
  if (!stop) return missing(param::kRoSpecStopTrigger, "no ROSpecStopTrigger").error();
  return std::nullopt;
}

}  // namespace

StatusOr<std::vector<Param>> paramsOf(std::span<const std::uint8_t> bytes) {
  auto params = parseParams(bytes);
  if (!params) return std::unexpected(Status{status::kParameterError, params.error().message});
  return std::move(*params);
}

std::optional<Status> checkIgnoredCustom(const Param& p, const ParseContext& ctx) {
  if (p.vendor_id == kImpinjVendorId && ctx.impinj_extensions) return std::nullopt;
  return parameterError(
      kCustomType, status::kPUnsupportedParameter,
      p.vendor_id == kImpinjVendorId
          ? fmt::format("Impinj parameter {} needs IMPINJ_ENABLE_EXTENSIONS first", p.subtype)
          : fmt::format("custom parameter of vendor {} is not supported", p.vendor_id));
}

std::optional<Status> checkAntennaId(std::uint16_t id, std::uint16_t parameter_type,
                                     const ParseContext& ctx) {
  if (id == 0 || std::ranges::find(ctx.ports, int{id}) != ctx.ports.end()) return std::nullopt;
  return parameterError(
      parameter_type, status::kPFieldError,
      fmt::format("antenna {} does not exist (the reader has {})", id, ctx.ports.size()),
      status::kAOutOfRange);
}

StatusOr<ReportSpec> parseReportSpec(std::span<const std::uint8_t> value, const ParseContext& ctx) {
  Cursor c(value);
  ReportSpec spec;
  const std::uint8_t trigger = c.u8();
  spec.n = c.u16();
  if (!c.ok()) return truncated(param::kRoReportSpec);
  if (trigger > 2) {
    return badField(param::kRoReportSpec,
                    fmt::format("ROReportTrigger {} is not supported (0, 1 or 2)", trigger));
  }
  spec.trigger = static_cast<ReportTrigger>(trigger);
  auto params = paramsOf(c.rest());
  if (!params) return std::unexpected(params.error());
  bool selector = false;
  for (const Param& p : *params) {
    if (p.type == param::kTagReportContentSelector) {
      Cursor s(p.value);
      const std::uint16_t bits = s.u16();
      if (!s.ok()) return truncated(p.type);
      auto bit = [bits](int b) { return (bits & (1u << b)) != 0; };
      ReportSelector& r = spec.selector;
      r.rospec_id = bit(15);
      r.spec_index = bit(14);
      r.inventory_parameter_spec_id = bit(13);
      r.antenna_id = bit(12);
      r.channel_index = bit(11);
      r.peak_rssi = bit(10);
      r.first_seen = bit(9);
      r.last_seen = bit(8);
      r.tag_seen_count = bit(7);
      selector = true;
    } else if (p.type == kCustomType) {
      if (p.vendor_id == kImpinjVendorId && ctx.impinj_extensions &&
          p.subtype == param::kImpinjTagReportContentSelector) {
        if (auto bad = parseImpinjSelector(p.value, spec.selector)) return std::unexpected(*bad);
      } else if (auto bad = checkIgnoredCustom(p, ctx)) {
        return std::unexpected(*bad);
      }
    }
  }
  if (!selector) {
    return missing(param::kTagReportContentSelector, "ROReportSpec has no content selector");
  }
  return spec;
}

StatusOr<RoSpec> parseRoSpec(std::span<const std::uint8_t> value, const ParseContext& ctx) {
  Cursor c(value);
  RoSpec spec;
  spec.id = c.u32();
  spec.priority = c.u8();
  const std::uint8_t state = c.u8();
  if (!c.ok()) return truncated(param::kRoSpec);
  if (spec.id == 0) return badField(param::kRoSpec, "ROSpecID 0 is reserved");
  if (state != 0) return badField(param::kRoSpec, "a new ROSpec must be in the Disabled state");
  auto params = paramsOf(c.rest());
  if (!params) return std::unexpected(params.error());
  bool boundary = false, ai = false;
  for (const Param& p : *params) {
    if (p.type == param::kRoBoundarySpec) {
      if (auto bad = parseBoundary(p.value, spec)) return std::unexpected(*bad);
      boundary = true;
    } else if (p.type == param::kAiSpec) {
      if (ai) {
        return std::unexpected(parameterError(p.type, status::kPOverflowParameter,
                                              "one AISpec per ROSpec is supported"));
      }
      if (auto bad = parseAiSpec(p.value, ctx, spec)) return std::unexpected(*bad);
      ai = true;
    } else if (p.type == param::kRoReportSpec) {
      auto report = parseReportSpec(p.value, ctx);
      if (!report) return std::unexpected(report.error());
      spec.report = *report;
    } else if (p.type == kCustomType) {
      if (auto bad = checkIgnoredCustom(p, ctx)) return std::unexpected(*bad);
    } else {
      return std::unexpected(parameterError(
          p.type, status::kPUnsupportedParameter,
          fmt::format("parameter {} is not supported in an ROSpec (AISpec only)", p.type)));
    }
  }
  if (!boundary) return missing(param::kRoBoundarySpec, "ROSpec has no ROBoundarySpec");
  if (!ai) return missing(param::kAiSpec, "ROSpec has no AISpec");
  return spec;
}

}  // namespace rfgrasp::sim::llrp
