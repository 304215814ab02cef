#pragma once
// The client's specs as the emulated reader keeps them (ROSpecs, the report spec), and their
// parsers. A parser's error is the LLRPStatus the response carries.

#include <cstdint>
#include <expected>
#include <optional>
#include <span>
#include <vector>

#include "sim/llrp_emulator/llrp_emulator.hpp"
#include "sim/llrp_emulator/llrp_messages.hpp"
#include "sim/llrp_emulator/llrp_wire.hpp"

namespace rfgrasp::sim::llrp {

template <typename T>
using StatusOr = std::expected<T, Status>;

/// ROReportTrigger values the emulator serves (LLRP 1.0.1 defines these three).
enum class ReportTrigger : std::uint8_t {
  kNone = 0,  ///< reports only on GET_REPORT
  kNTagsOrEndOfAiSpec = 1,
  kNTagsOrEndOfRoSpec = 2,
};

/// When to report, and what.
struct ReportSpec {
  ReportTrigger trigger = ReportTrigger::kNTagsOrEndOfAiSpec;
  std::uint16_t n = 1;  ///< reads per report; 0: only at the end of the spec
  ReportSelector selector;
};

/// One ROSpec: a boundary spec, one AISpec with one InventoryParameterSpec, and an optional
/// report spec that overrides the reader's for this ROSpec.
struct RoSpec {
  std::uint32_t id = 0;
  std::uint8_t priority = 0;
  LlrpRoSpecState state = LlrpRoSpecState::kDisabled;
  bool start_immediate = false;  ///< otherwise the start trigger is null (START_ROSPEC)
  double duration_s = 0.0;       ///< ROSpec stop trigger; 0: null
  double ai_duration_s = 0.0;    ///< AISpec stop trigger; 0: null
  std::vector<int> antennas;     ///< empty: all of the reader's
  std::uint16_t inventory_parameter_spec_id = 0;
  std::optional<ReportSpec> report;
};

/// Whether the Impinj custom parameters are accepted (after IMPINJ_ENABLE_EXTENSIONS).
struct ParseContext {
  std::span<const int> ports;
  bool impinj_extensions = false;
};

/// The list of parameters of a message or parameter body; a framing error is M_ParameterError.
StatusOr<std::vector<Param>> paramsOf(std::span<const std::uint8_t> bytes);

/// Checks a custom parameter the emulator does not act on: accepted (ignored) when the Impinj
/// extensions are on and it is Impinj's, refused otherwise.
std::optional<Status> checkIgnoredCustom(const Param& p, const ParseContext& ctx);

/// An antenna id as a client names one: 0 (all) or one of the reader's ports.
std::optional<Status> checkAntennaId(std::uint16_t id, std::uint16_t parameter_type,
                                     const ParseContext& ctx);

/// An ROReportSpec parameter's value.
StatusOr<ReportSpec> parseReportSpec(std::span<const std::uint8_t> value, const ParseContext& ctx);

/// An ROSpec parameter's value (as ADD_ROSPEC carries it).
StatusOr<RoSpec> parseRoSpec(std::span<const std::uint8_t> value, const ParseContext& ctx);

}  // namespace rfgrasp::sim::llrp
