#include "sim/llrp_emulator/llrp_wire.hpp"

#include <fmt/format.h>

namespace rfgrasp::sim::llrp {

namespace {

void putBe(Bytes& out, std::uint64_t v, int n) {
  for (int i = n - 1; i >= 0; --i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

void patchBe(Bytes& out, std::size_t at, std::uint64_t v, int n) {
  for (int i = 0; i < n; ++i) {
    out[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * (n - 1 - i)));
  }
}

}  // namespace

Writer::Writer(std::uint16_t type, std::uint32_t message_id) {
  putBe(out_, (std::uint16_t{kVersion} << 10) | (type & 0x3FF), 2);
  putBe(out_, 0, 4);  // length, patched by finish()
  putBe(out_, message_id, 4);
}

Writer Writer::custom(std::uint32_t vendor_id, std::uint8_t subtype, std::uint32_t message_id) {
  Writer w(kCustomType, message_id);
  w.u32(vendor_id);
  w.u8(subtype);
  return w;
}

void Writer::u8(std::uint8_t v) { out_.push_back(v); }
void Writer::u16(std::uint16_t v) { putBe(out_, v, 2); }
void Writer::u32(std::uint32_t v) { putBe(out_, v, 4); }
void Writer::u64(std::uint64_t v) { putBe(out_, v, 8); }
void Writer::bytes(std::span<const std::uint8_t> b) { out_.insert(out_.end(), b.begin(), b.end()); }

void Writer::utf8(std::string_view text) {
  u16(static_cast<std::uint16_t>(text.size()));
  out_.insert(out_.end(), text.begin(), text.end());
}

void Writer::tv(std::uint8_t type) { out_.push_back(static_cast<std::uint8_t>(0x80 | type)); }

std::size_t Writer::beginParam(std::uint16_t type) {
  const std::size_t mark = out_.size();
  putBe(out_, type & 0x3FF, 2);
  putBe(out_, 0, 2);
  return mark;
}

std::size_t Writer::beginCustomParam(std::uint32_t vendor_id, std::uint32_t subtype) {
  const std::size_t mark = beginParam(kCustomType);
  u32(vendor_id);
  u32(subtype);
  return mark;
}

void Writer::endParam(std::size_t mark) { patchBe(out_, mark + 2, out_.size() - mark, 2); }

Bytes Writer::finish() && {
  patchBe(out_, 2, out_.size(), 4);
  return std::move(out_);
}

Header readHeader(std::span<const std::uint8_t> b) {
  Cursor c(b);
  const std::uint16_t word = c.u16();
  Header h;
  h.version = static_cast<std::uint8_t>((word >> 10) & 0x7);
  h.type = word & 0x3FF;
  h.length = c.u32();
  h.id = c.u32();
  return h;
}

std::size_t tvValueBytes(std::uint8_t type) {
  switch (type) {
    case 1:  // AntennaID
    case 7:  // ChannelIndex
    case 8:  // TagSeenCount
    case 10:
    case 11:
    case 12:
    case 14:
    case 15:
    case 17:
    case 19:
    case 20:
      return 2;
    case 2:  // the four timestamps
    case 3:
    case 4:
    case 5:
      return 8;
    case 6:  // PeakRSSI
      return 1;
    case 9:  // ROSpecID
    case 16:
    case 18:
      return 4;
    case 13:  // EPC-96
      return 12;
    default:
      return 0;
  }
}

Expected<std::vector<Param>> parseParams(std::span<const std::uint8_t> bytes) {
  std::vector<Param> params;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    Param p;
    if ((bytes[pos] & 0x80) != 0) {
      p.is_tv = true;
      p.type = bytes[pos] & 0x7F;
      const std::size_t n = tvValueBytes(static_cast<std::uint8_t>(p.type));
      if (n == 0) return fail(ErrorCode::kParse, fmt::format("unknown TV parameter {}", p.type));
      if (pos + 1 + n > bytes.size()) {
        return fail(ErrorCode::kParse, fmt::format("TV parameter {} is cut short", p.type));
      }
      p.value = bytes.subspan(pos + 1, n);
      pos += 1 + n;
    } else {
      if (pos + 4 > bytes.size()) return fail(ErrorCode::kParse, "parameter header is cut short");
      Cursor c(bytes.subspan(pos, 4));
      p.type = c.u16() & 0x3FF;
      const std::size_t len = c.u16();
      if (len < 4 || pos + len > bytes.size()) {
        return fail(ErrorCode::kParse, fmt::format("parameter {} has length {} but {} bytes remain",
                                                   p.type, len, bytes.size() - pos));
      }
      p.value = bytes.subspan(pos + 4, len - 4);
      if (p.type == kCustomType) {
        Cursor v(p.value);
        p.vendor_id = v.u32();
        p.subtype = v.u32();
        if (!v.ok()) return fail(ErrorCode::kParse, "custom parameter shorter than its ids");
        p.value = v.rest();
      }
      pos += len;
    }
    params.push_back(p);
  }
  return params;
}

std::uint64_t Cursor::take(std::size_t n) {
  if (pos_ + n > bytes_.size()) {
    ok_ = false;
    pos_ = bytes_.size();
    return 0;
  }
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v = (v << 8) | bytes_[pos_ + i];
  pos_ += n;
  return v;
}

std::uint8_t Cursor::u8() { return static_cast<std::uint8_t>(take(1)); }
std::uint16_t Cursor::u16() { return static_cast<std::uint16_t>(take(2)); }
std::uint32_t Cursor::u32() { return static_cast<std::uint32_t>(take(4)); }
std::span<const std::uint8_t> Cursor::rest() const { return bytes_.subspan(pos_); }

}  // namespace rfgrasp::sim::llrp
