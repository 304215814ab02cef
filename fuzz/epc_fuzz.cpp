// EPC hex and SGTIN-96: parsing any text, decoding any 96 bits; what decodes encodes back to the
// same bits, and what parses prints back as the same (upper-case) hex.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/rf/epc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rfgrasp::rf;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (auto epc = parseEpcHex(text)) {
    if (auto again = parseEpcHex(toHex(*epc)); !again || toHex(*again) != toHex(*epc)) {
      __builtin_trap();
    }
    if (auto s = decodeSgtin96(*epc)) {
      auto bits = encodeSgtin96(*s);
      if (!bits || toHex(*bits) != toHex(*epc)) __builtin_trap();
    }
  }
  (void)validateGtin14(text);
  // gs1CheckDigit's contract is decimal digits (it aborts otherwise): only those are given.
  const std::string_view digits = text.substr(0, 32);
  if (!digits.empty() && digits.find_first_not_of("0123456789") == std::string_view::npos) {
    (void)gs1CheckDigit(digits);
  }
  return 0;
}
