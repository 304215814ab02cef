// The LLRP driver's codec: whatever bytes a reader (or a broken link) sends, the framer and every
// decoder give a value or an error with a message (never undefined behaviour), the framer never
// consumes more than it was given, and mapped reads stay within their documented ranges.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

#include "drivers/llrp/llrp_codec.hpp"

namespace {

void check(bool ok) {
  if (!ok) __builtin_trap();
}

template <typename T>
void checkResult(const rfgrasp::Expected<T>& result) {
  if (!result) check(!result.error().message.empty());
}

void decodeAll(const rfgrasp::drivers::llrp::Message& m) {
  using namespace rfgrasp::drivers::llrp;
  checkResult(decodeStatus(m));
  checkResult(checkResponse(m));
  checkResult(customHeader(m));
  checkResult(decodeCapabilities(m));
  checkResult(decodeReaderEvent(m));
  const auto reports = decodeRoAccessReport(m);
  checkResult(reports);
  if (!reports) return;
  const std::vector<double> channels{902.75e6, 903.25e6};
  DropCounts drops;
  std::size_t mapped = 0;
  for (const TagReport& r : *reports) {
    check(r.epc.size() == (r.epc_bits + 7) / 8);
    const auto read = toTagRead(r, channels, StampReference{0, 0.0}, 1.0, drops);
    if (!read) continue;
    ++mapped;
    check(read->phase_rad >= 0.0 && read->phase_rad < 2 * std::numbers::pi);
    check(read->frequency_hz == channels[0] || read->frequency_hz == channels[1]);
    check(std::isfinite(read->stamp_s) && std::isfinite(read->rssi_dbm));
  }
  check(mapped + drops.total() == reports->size());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rfgrasp::drivers::llrp;
  const std::span<const std::uint8_t> bytes(data, size);
  // The framer over the stream, as the connection runs it.
  std::size_t at = 0;
  while (at < bytes.size()) {
    std::size_t consumed = 0;
    const auto taken = takeMessage(bytes.subspan(at), consumed);
    checkResult(taken);
    if (!taken || !*taken) break;
    check(consumed >= kHeaderBytes && consumed <= bytes.size() - at);
    decodeAll(**taken);
    at += consumed;
  }
  // The same bytes as the body of each message type, so every decoder sees them unframed.
  for (const std::uint16_t type :
       {msg::kGetReaderCapabilitiesResponse, msg::kRoAccessReport, msg::kReaderEventNotification,
        msg::kCustomMessage, msg::kErrorMessage}) {
    decodeAll(Message{type, 1, std::vector<std::uint8_t>(bytes.begin(), bytes.end())});
  }
  // And as a parameter list at every depth the decoders reach.
  for (int depth = 0; depth <= kMaxNestingDepth + 1; depth += 3)
    checkResult(splitParams(bytes, depth));
  return 0;
}
