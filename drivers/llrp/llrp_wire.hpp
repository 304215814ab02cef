#pragma once
// Big-endian byte helpers shared by the codec's encoders and decoders (internal).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace rfgrasp::drivers::llrp {

/// Reads a big-endian value at `at`; the caller has checked that the bytes are there.
inline std::uint16_t readU16(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint16_t>(b[at] << 8 | b[at + 1]);
}
inline std::uint32_t readU32(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint32_t>(readU16(b, at)) << 16 | readU16(b, at + 2);
}
inline std::uint64_t readU64(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint64_t>(readU32(b, at)) << 32 | readU32(b, at + 4);
}

/// Appends big-endian fields; begin/end patch a TLV parameter's length once its body is written.
struct Writer {
  std::vector<std::uint8_t> out;
  void u8(std::uint8_t v) { out.push_back(v); }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v >> 8));
    u8(static_cast<std::uint8_t>(v));
  }
  void u32(std::uint32_t v) {
    u16(static_cast<std::uint16_t>(v >> 16));
    u16(static_cast<std::uint16_t>(v));
  }
  void bytes(std::span<const std::uint8_t> b) { out.insert(out.end(), b.begin(), b.end()); }
  /// Starts a TLV parameter; returns where its header is.
  std::size_t begin(std::uint16_t type) {
    const std::size_t at = out.size();
    u16(type & 0x3FF);
    u16(0);
    return at;
  }
  /// Ends the TLV parameter started at `at`, writing its length.
  void end(std::size_t at) {
    const auto length = static_cast<std::uint16_t>(out.size() - at);
    out[at + 2] = static_cast<std::uint8_t>(length >> 8);
    out[at + 3] = static_cast<std::uint8_t>(length);
  }
};

}  // namespace rfgrasp::drivers::llrp
