#include "sim/robotiq_emulator/modbus_codec.hpp"

namespace rfgrasp::sim::modbus {

namespace {

std::uint16_t be16(std::span<const std::uint8_t> bytes, std::size_t at) {
  return static_cast<std::uint16_t>((bytes[at] << 8) | bytes[at + 1]);
}

void putBe16(std::vector<std::uint8_t>& out, std::uint16_t value) {
  out.push_back(static_cast<std::uint8_t>(value >> 8));
  out.push_back(static_cast<std::uint8_t>(value & 0xFF));
}

}  // namespace

std::uint16_t crc16(std::span<const std::uint8_t> bytes) {
  std::uint16_t crc = 0xFFFF;
  for (const std::uint8_t b : bytes) {
    crc ^= b;
    for (int bit = 0; bit < 8; ++bit) {
      const bool lsb = (crc & 1) != 0;
      crc = static_cast<std::uint16_t>(crc >> 1);
      if (lsb) crc ^= 0xA001;
    }
  }
  return crc;
}

std::vector<std::uint8_t> withCrc(std::vector<std::uint8_t> frame) {
  const std::uint16_t crc = crc16(frame);
  frame.push_back(static_cast<std::uint8_t>(crc & 0xFF));
  frame.push_back(static_cast<std::uint8_t>(crc >> 8));
  return frame;
}

bool crcValid(std::span<const std::uint8_t> frame) {
  if (frame.size() < 3) return false;
  const std::uint16_t crc = crc16(frame.first(frame.size() - 2));
  return frame[frame.size() - 2] == (crc & 0xFF) && frame[frame.size() - 1] == (crc >> 8);
}

std::optional<std::size_t> rtuRequestLength(std::span<const std::uint8_t> head) {
  if (head.size() < 2) return 0;
  switch (head[1]) {
    case kReadHoldingRegisters:
    case kReadInputRegisters:
    case kWriteSingleRegister:
      return 8;  // address, function, 2 + 2 bytes, CRC
    case kWriteMultipleRegisters:
      if (head.size() < 7) return 0;
      return 9 + static_cast<std::size_t>(head[6]);  // 7 header bytes, data, CRC
    default:
      return std::nullopt;
  }
}

std::optional<Mbap> parseMbap(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kMbapSize) return std::nullopt;
  return Mbap{be16(bytes, 0), be16(bytes, 2), be16(bytes, 4), bytes[6]};
}

std::vector<std::uint8_t> mbapFrame(std::uint16_t transaction_id, std::uint8_t unit_id,
                                    std::span<const std::uint8_t> pdu, std::uint16_t protocol_id) {
  std::vector<std::uint8_t> out;
  out.reserve(kMbapSize + pdu.size());
  putBe16(out, transaction_id);
  putBe16(out, protocol_id);
  putBe16(out, static_cast<std::uint16_t>(pdu.size() + 1));
  out.push_back(unit_id);
  out.insert(out.end(), pdu.begin(), pdu.end());
  return out;
}

std::vector<std::uint8_t> exceptionPdu(std::uint8_t function, std::uint8_t code) {
  return {static_cast<std::uint8_t>(function | 0x80), code};
}

std::vector<std::uint8_t> servePdu(std::span<const std::uint8_t> pdu, RegisterBank& bank) {
  if (pdu.empty()) return exceptionPdu(0, kIllegalFunction);
  const std::uint8_t fc = pdu[0];
  switch (fc) {
    case kReadHoldingRegisters:
    case kReadInputRegisters: {
      if (pdu.size() != 5) return exceptionPdu(fc, kIllegalDataValue);
      const std::uint16_t address = be16(pdu, 1), count = be16(pdu, 3);
      if (count < 1 || count > kMaxReadCount) return exceptionPdu(fc, kIllegalDataValue);
      std::vector<std::uint16_t> regs(count);
      if (auto e = bank.read(address, regs, fc == kReadInputRegisters)) return exceptionPdu(fc, e);
      std::vector<std::uint8_t> out{fc, static_cast<std::uint8_t>(2 * count)};
      for (const std::uint16_t r : regs) putBe16(out, r);
      return out;
    }
    case kWriteSingleRegister: {
      if (pdu.size() != 5) return exceptionPdu(fc, kIllegalDataValue);
      const std::uint16_t value = be16(pdu, 3);
      if (auto e = bank.write(be16(pdu, 1), std::span(&value, 1))) return exceptionPdu(fc, e);
      return {pdu.begin(), pdu.end()};  // the reply echoes the request
    }
    case kWriteMultipleRegisters: {
      if (pdu.size() < 6) return exceptionPdu(fc, kIllegalDataValue);
      const std::uint16_t address = be16(pdu, 1), count = be16(pdu, 3);
      const std::uint8_t byte_count = pdu[5];
      if (count < 1 || count > kMaxWriteCount || byte_count != 2 * count ||
          pdu.size() != 6u + byte_count) {
        return exceptionPdu(fc, kIllegalDataValue);
      }
      std::vector<std::uint16_t> values(count);
      for (std::size_t i = 0; i < count; ++i) values[i] = be16(pdu, 6 + 2 * i);
      if (auto e = bank.write(address, values)) return exceptionPdu(fc, e);
      std::vector<std::uint8_t> out{fc};
      putBe16(out, address);
      putBe16(out, count);
      return out;
    }
    default:
      return exceptionPdu(fc, kIllegalFunction);
  }
}

}  // namespace rfgrasp::sim::modbus
