#pragma once
// Big-endian encoding and decoding for the binary UR interfaces (RTDE, primary). Written for the
// emulator alone, independent of any driver's codec, so that a bug cannot hide in both.

#include <bit>
#include <cstdint>
#include <string>
#include <string_view>

namespace rfgrasp::sim {

/// Appends big-endian values to a byte string.
class ByteWriter {
 public:
  void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void i8(std::int8_t v) { u8(static_cast<std::uint8_t>(v)); }
  void u16(std::uint16_t v) { put(v, 2); }
  void u32(std::uint32_t v) { put(v, 4); }
  void i32(std::int32_t v) { put(static_cast<std::uint32_t>(v), 4); }
  void u64(std::uint64_t v) { put(v, 8); }
  void f64(double v) { put(std::bit_cast<std::uint64_t>(v), 8); }
  void bytes(std::string_view s) { out_.append(s); }
  /// Overwrites a big-endian uint16 at `offset` (a length field written last).
  void patchU16(std::size_t offset, std::uint16_t v) {
    out_[offset] = static_cast<char>(v >> 8);
    out_[offset + 1] = static_cast<char>(v & 0xff);
  }
  void patchI32(std::size_t offset, std::int32_t v) {
    const auto u = static_cast<std::uint32_t>(v);
    for (int i = 0; i < 4; ++i) out_[offset + i] = static_cast<char>(u >> (24 - 8 * i));
  }
  [[nodiscard]] std::size_t size() const { return out_.size(); }
  [[nodiscard]] const std::string& str() const { return out_; }
  std::string take() { return std::move(out_); }

 private:
  void put(std::uint64_t v, int n) {
    for (int i = n - 1; i >= 0; --i) out_.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  }
  std::string out_;
};

/// Reads big-endian values from a byte view. Reading past the end yields zeros and clears ok(),
/// so a parser reads all fields and checks once.
class ByteReader {
 public:
  explicit ByteReader(std::string_view data) : data_(data) {}
  std::uint8_t u8() { return static_cast<std::uint8_t>(get(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(get(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(get(4)); }
  std::int32_t i32() { return static_cast<std::int32_t>(static_cast<std::uint32_t>(get(4))); }
  std::uint64_t u64() { return get(8); }
  double f64() { return std::bit_cast<double>(get(8)); }
  /// The next n bytes (fewer, and !ok(), when the data ends first).
  std::string_view bytes(std::size_t n) {
    if (n > remaining()) {
      ok_ = false;
      n = remaining();
    }
    std::string_view s = data_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::string_view rest() { return bytes(remaining()); }
  [[nodiscard]] std::size_t remaining() const { return data_.size() - pos_; }
  [[nodiscard]] bool ok() const { return ok_; }

 private:
  std::uint64_t get(std::size_t n) {
    if (n > remaining()) {
      ok_ = false;
      pos_ = data_.size();
      return 0;
    }
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) {
      v = (v << 8) | static_cast<std::uint8_t>(data_[pos_ + i]);
    }
    pos_ += n;
    return v;
  }
  std::string_view data_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace rfgrasp::sim
