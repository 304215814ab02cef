#pragma once
// Hand-built LLRP bytes for the tests, written from the spec independently of the codec's
// encoders so that the two check each other.

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace rfgrasp::drivers::llrp::testing {

using B = std::vector<std::uint8_t>;

inline void put16(B& b, unsigned v) {
  b.push_back(static_cast<std::uint8_t>(v >> 8));
  b.push_back(static_cast<std::uint8_t>(v));
}
inline void put32(B& b, std::uint32_t v) {
  put16(b, v >> 16);
  put16(b, v & 0xFFFF);
}
inline B cat(std::initializer_list<B> parts) {
  B out;
  for (const B& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}
inline B u16(unsigned v) {
  B b;
  put16(b, v);
  return b;
}
inline B u32(std::uint32_t v) {
  B b;
  put32(b, v);
  return b;
}
/// A TLV parameter.
inline B tlv(unsigned type, const B& body) {
  B b;
  put16(b, type);
  put16(b, static_cast<unsigned>(body.size() + 4));
  b.insert(b.end(), body.begin(), body.end());
  return b;
}
/// A whole message, version 1.
inline B message(unsigned type, std::uint32_t id, const B& body) {
  B b;
  put16(b, (1u << 10) | type);
  put32(b, static_cast<std::uint32_t>(body.size() + 10));
  put32(b, id);
  b.insert(b.end(), body.begin(), body.end());
  return b;
}
/// An LLRPStatus parameter.
inline B status(unsigned code, const std::string& text = "") {
  B body = u16(code);
  put16(body, static_cast<unsigned>(text.size()));
  body.insert(body.end(), text.begin(), text.end());
  return tlv(287, body);
}
/// An Impinj custom parameter with a 16-bit value.
inline B impinj16(std::uint32_t subtype, unsigned value) {
  return tlv(1023, cat({u32(25882), u32(subtype), u16(value)}));
}
/// READER_EVENT_NOTIFICATION with a UTCTimestamp and one event parameter.
inline B readerEvent(const B& event) {
  return message(63, 0, tlv(246, cat({tlv(128, B(8, 0)), event})));
}
/// A TagReportData with EPC-96 (bytes 0..11 + `epc_seed`), antenna, channel, phase and RSSI.
inline B tagReport(std::uint8_t epc_seed, unsigned antenna, unsigned channel, unsigned phase,
                   int rssi_cdbm, std::uint64_t first_seen_us) {
  B b{0x8D};
  for (std::uint8_t i = 0; i < 12; ++i) b.push_back(static_cast<std::uint8_t>(epc_seed + i));
  b.push_back(0x81);
  put16(b, antenna);
  b.push_back(0x86);
  b.push_back(static_cast<std::uint8_t>(static_cast<std::int8_t>(rssi_cdbm / 100)));
  b.push_back(0x87);
  put16(b, channel);
  b.push_back(0x82);
  put32(b, static_cast<std::uint32_t>(first_seen_us >> 32));
  put32(b, static_cast<std::uint32_t>(first_seen_us));
  return tlv(240,
             cat({b, impinj16(56, phase), impinj16(57, static_cast<std::uint16_t>(rssi_cdbm))}));
}
/// GET_READER_CAPABILITIES_RESPONSE: `antennas` ports, power 10..30 dBm (index 1..3), and a
/// three-channel hop table 902.75, 903.25, 903.75 MHz with hop table id 1.
inline B capabilitiesResponse(std::uint32_t id, unsigned antennas) {
  const B general = tlv(137, cat({u16(antennas), u16(0x4000), u32(25882), u32(2001007), u16(0)}));
  const B power = cat({tlv(145, cat({u16(1), u16(1000)})), tlv(145, cat({u16(2), u16(2000)})),
                       tlv(145, cat({u16(3), u16(3000)}))});
  const B hop = tlv(147, cat({B{1, 0}, u16(3), u32(902750), u32(903250), u32(903750)}));
  const B frequency = tlv(146, cat({B{0x80}, hop}));
  const B regulatory = tlv(143, cat({u16(840), u16(1), tlv(144, cat({power, frequency}))}));
  return message(11, id, cat({status(0), general, regulatory}));
}

}  // namespace rfgrasp::drivers::llrp::testing
