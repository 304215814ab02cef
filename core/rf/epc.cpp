#include "core/rf/epc.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>

namespace rfgrasp::rf {
namespace {

// SGTIN-96 partition table (TDS table 14-2): company prefix bits/digits, item reference
// bits/digits; the two always share 44 bits and 13 digits.
struct Partition {
  int prefix_bits;
  int prefix_digits;
  int item_bits;
  int item_digits;
};
constexpr std::array<Partition, 7> kPartitions{{{40, 12, 4, 1},
                                                {37, 11, 7, 2},
                                                {34, 10, 10, 3},
                                                {30, 9, 14, 4},
                                                {27, 8, 17, 5},
                                                {24, 7, 20, 6},
                                                {20, 6, 24, 7}}};

constexpr std::uint64_t pow10(int n) {
  std::uint64_t v = 1;
  for (int i = 0; i < n; ++i) v *= 10;
  return v;
}

bool allDigits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Bit field access over the 96-bit EPC, bit 0 being the most significant bit of byte 0.
std::uint64_t getBits(const hw::Epc& epc, int first, int count) {
  std::uint64_t v = 0;
  for (int i = first; i < first + count; ++i) {
    const int bit = (epc[static_cast<std::size_t>(i / 8)] >> (7 - i % 8)) & 1;
    v = (v << 1) | static_cast<std::uint64_t>(bit);
  }
  return v;
}

void setBits(hw::Epc& epc, int first, int count, std::uint64_t value) {
  for (int i = first + count - 1; i >= first; --i) {
    const auto byte = static_cast<std::size_t>(i / 8);
    const auto mask = static_cast<std::uint8_t>(1u << (7 - i % 8));
    if (value & 1u) {
      epc[byte] = static_cast<std::uint8_t>(epc[byte] | mask);
    } else {
      epc[byte] = static_cast<std::uint8_t>(epc[byte] & ~mask);
    }
    value >>= 1;
  }
}

std::string zeroPadded(std::uint64_t value, int digits) {
  return fmt::format("{:0{}d}", value, digits);
}

}  // namespace

Expected<hw::Epc> parseEpcHex(std::string_view hex) {
  if (hex.size() != 24) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("EPC '{}' has {} characters; expected 24 hexadecimal characters "
                            "(96 bits)",
                            hex, hex.size()));
  }
  hw::Epc epc{};
  for (std::size_t i = 0; i < hex.size(); ++i) {
    const int v = hexValue(hex[i]);
    if (v < 0) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("EPC '{}' has '{}' at position {}; expected a hexadecimal digit "
                              "0-9 or A-F",
                              hex, hex[i], i));
    }
    epc[i / 2] = static_cast<std::uint8_t>(epc[i / 2] | (i % 2 == 0 ? v << 4 : v));
  }
  return epc;
}

std::string toHex(const hw::Epc& epc) {
  std::string s;
  s.reserve(24);
  for (auto b : epc) s += fmt::format("{:02X}", b);
  return s;
}

int Sgtin96::partition() const {
  for (std::size_t p = 0; p < kPartitions.size(); ++p) {
    if (kPartitions[p].prefix_digits == static_cast<int>(company_prefix.size())) {
      return static_cast<int>(p);
    }
  }
  return -1;
}

std::string Sgtin96::gtin14() const {
  if (item_reference.empty()) return {};
  std::string body = item_reference.substr(0, 1) + company_prefix + item_reference.substr(1);
  if (body.size() != 13 || !allDigits(body)) return {};
  return body + static_cast<char>('0' + gs1CheckDigit(body));
}

std::string Sgtin96::pureIdentityUri() const {
  return fmt::format("urn:epc:id:sgtin:{}.{}.{}", company_prefix, item_reference, serial);
}

int gs1CheckDigit(std::string_view digits) {
  int sum = 0;
  bool triple = true;  // the rightmost digit of the body carries weight 3
  for (auto it = digits.rbegin(); it != digits.rend(); ++it) {
    RFGRASP_CHECK(*it >= '0' && *it <= '9', "gs1CheckDigit needs decimal digits");
    sum += (*it - '0') * (triple ? 3 : 1);
    triple = !triple;
  }
  return (10 - sum % 10) % 10;
}

Expected<void> validateGtin14(std::string_view gtin14) {
  if (gtin14.size() != 14 || !allDigits(gtin14)) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("GTIN '{}' is not 14 decimal digits", gtin14));
  }
  const int expected = gs1CheckDigit(gtin14.substr(0, 13));
  if (gtin14[13] - '0' != expected) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("GTIN '{}' has check digit {}; the digits before it give {}", gtin14,
                            gtin14[13], expected));
  }
  return {};
}

Expected<Sgtin96> decodeSgtin96(const hw::Epc& epc) {
  const auto header = getBits(epc, 0, 8);
  if (header != kSgtin96Header) {
    return fail(
        ErrorCode::kInvalidArgument,
        fmt::format("EPC {} has header 0x{:02X}; an SGTIN-96 has header 0x30", toHex(epc), header));
  }
  Sgtin96 s;
  s.filter = static_cast<int>(getBits(epc, 8, 3));
  const auto partition = static_cast<int>(getBits(epc, 11, 3));
  if (partition > 6) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("EPC {} has SGTIN partition 7; valid partitions are 0-6", toHex(epc)));
  }
  const auto& p = kPartitions[static_cast<std::size_t>(partition)];
  const auto prefix = getBits(epc, 14, p.prefix_bits);
  const auto item = getBits(epc, 14 + p.prefix_bits, p.item_bits);
  if (prefix >= pow10(p.prefix_digits)) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("EPC {}: company prefix value {} does not fit the {} digits of "
                            "partition {}",
                            toHex(epc), prefix, p.prefix_digits, partition));
  }
  if (item >= pow10(p.item_digits)) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("EPC {}: item reference value {} does not fit the {} digits of "
                            "partition {}",
                            toHex(epc), item, p.item_digits, partition));
  }
  s.company_prefix = zeroPadded(prefix, p.prefix_digits);
  s.item_reference = zeroPadded(item, p.item_digits);
  s.serial = getBits(epc, 58, 38);
  return s;
}

Expected<hw::Epc> encodeSgtin96(const Sgtin96& f) {
  if (f.filter < 0 || f.filter > 7) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("SGTIN filter {} is out of range; expected 0-7", f.filter));
  }
  const int partition = f.partition();
  if (partition < 0 || !allDigits(f.company_prefix)) {
    return fail(
        ErrorCode::kInvalidArgument,
        fmt::format("SGTIN company prefix '{}' must be 6 to 12 decimal digits", f.company_prefix));
  }
  const auto& p = kPartitions[static_cast<std::size_t>(partition)];
  if (static_cast<int>(f.item_reference.size()) != p.item_digits || !allDigits(f.item_reference)) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("SGTIN item reference '{}' must be {} decimal digits (13 minus the "
                            "{}-digit company prefix)",
                            f.item_reference, p.item_digits, p.prefix_digits));
  }
  if (f.serial > kSgtin96MaxSerial) {
    return fail(
        ErrorCode::kInvalidArgument,
        fmt::format("SGTIN serial {} does not fit 38 bits (max {})", f.serial, kSgtin96MaxSerial));
  }
  hw::Epc epc{};
  setBits(epc, 0, 8, kSgtin96Header);
  setBits(epc, 8, 3, static_cast<std::uint64_t>(f.filter));
  setBits(epc, 11, 3, static_cast<std::uint64_t>(partition));
  setBits(epc, 14, p.prefix_bits, std::stoull(f.company_prefix));
  setBits(epc, 14 + p.prefix_bits, p.item_bits, std::stoull(f.item_reference));
  setBits(epc, 58, 38, f.serial);
  return epc;
}

Expected<Sgtin96> sgtinFromGtin(std::string_view gtin14, int company_prefix_digits,
                                std::uint64_t serial, int filter) {
  if (auto ok = validateGtin14(gtin14); !ok) return std::unexpected(ok.error());
  if (company_prefix_digits < 6 || company_prefix_digits > 12) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("company prefix length {} is out of range; expected 6-12 digits",
                            company_prefix_digits));
  }
  Sgtin96 s;
  s.filter = filter;
  s.serial = serial;
  const auto n = static_cast<std::size_t>(company_prefix_digits);
  s.company_prefix = std::string(gtin14.substr(1, n));
  s.item_reference = std::string(gtin14.substr(0, 1)) + std::string(gtin14.substr(1 + n, 12 - n));
  if (auto epc = encodeSgtin96(s); !epc) return std::unexpected(epc.error());
  return s;
}

}  // namespace rfgrasp::rf
