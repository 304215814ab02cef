#pragma once
// EPC identifiers: 96-bit EPCs as 24 hex characters, and the GS1 SGTIN-96 scheme (EPC Tag Data
// Standard 1.x, section 14.5.1) whose company prefix and item reference give the item's GTIN-14,
// i.e. its class. Malformed input returns an Error naming what is wrong; nothing throws.

#include <cstdint>
#include <string>
#include <string_view>

#include "core/common/error.hpp"
#include "core/hw/types.hpp"

namespace rfgrasp::rf {

/// Parses exactly 24 hexadecimal characters (either case) into an EPC, most significant first.
Expected<hw::Epc> parseEpcHex(std::string_view hex);

/// 24 upper-case hexadecimal characters.
std::string toHex(const hw::Epc& epc);

/// The header byte that marks an SGTIN-96.
inline constexpr std::uint8_t kSgtin96Header = 0x30;
/// The largest SGTIN-96 serial (38 bits).
inline constexpr std::uint64_t kSgtin96MaxSerial = (std::uint64_t{1} << 38) - 1;

/// The fields of an SGTIN-96. Company prefix and item reference are decimal digit strings whose
/// lengths always add up to 13; the item reference starts with the GTIN's indicator digit.
struct Sgtin96 {
  int filter = 0;              ///< 0..7 (1 = point of sale item)
  std::string company_prefix;  ///< 6..12 digits; its length fixes the partition
  std::string item_reference;  ///< 13 - company_prefix digits, indicator digit first
  std::uint64_t serial = 0;    ///< 0..2^38-1

  /// The partition value (0..6) that the company prefix length implies.
  [[nodiscard]] int partition() const;
  /// GTIN-14: indicator digit, company prefix, rest of item reference, check digit.
  [[nodiscard]] std::string gtin14() const;
  /// The pure identity URI, e.g. urn:epc:id:sgtin:0614141.812345.6789.
  [[nodiscard]] std::string pureIdentityUri() const;

  friend bool operator==(const Sgtin96&, const Sgtin96&) = default;
};

/// Decodes an SGTIN-96; fails when the header is not 0x30, the partition is 7, or a field's
/// value does not fit its number of digits.
Expected<Sgtin96> decodeSgtin96(const hw::Epc& epc);

/// Encodes an SGTIN-96; fails when a field is out of range or not all digits.
Expected<hw::Epc> encodeSgtin96(const Sgtin96& fields);

/// The SGTIN fields for a GTIN-14 (check digit verified) whose company prefix has
/// `company_prefix_digits` digits (6..12), with the given serial and filter.
Expected<Sgtin96> sgtinFromGtin(std::string_view gtin14, int company_prefix_digits,
                                std::uint64_t serial, int filter = 1);

/// The GS1 check digit (0..9) of a string of decimal digits (the GTIN without its last digit).
/// Precondition: all characters are digits.
int gs1CheckDigit(std::string_view digits);

/// Fails unless `gtin14` is 14 digits with a correct check digit.
Expected<void> validateGtin14(std::string_view gtin14);

}  // namespace rfgrasp::rf
