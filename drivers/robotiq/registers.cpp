#include "drivers/robotiq/registers.hpp"

#include <fmt/format.h>

#include <cmath>

namespace rfgrasp::drivers::robotiq {

namespace {

std::uint16_t pack(std::uint8_t high, std::uint8_t low) {
  return static_cast<std::uint16_t>((high << 8) | low);
}
std::uint8_t highByte(std::uint16_t reg) { return static_cast<std::uint8_t>(reg >> 8); }
std::uint8_t lowByte(std::uint16_t reg) { return static_cast<std::uint8_t>(reg & 0xFF); }

// The byte for where `value` lies in [lo, hi], rounded; NaN and values below lo give 0 (the
// comparisons are written so that NaN never reaches the cast, which would be undefined).
std::uint8_t toCount(double value, double lo, double hi) {
  if (!(value > lo)) return 0;
  if (!(value < hi)) return 255;
  return static_cast<std::uint8_t>(std::lround((value - lo) / (hi - lo) * 255.0));
}
// Exact at both ends, so that 255 never maps a rounding error above hi (which a range check
// downstream would refuse).
double fromCount(std::uint8_t count, double lo, double hi) {
  if (count == 255) return hi;
  return lo + (hi - lo) * static_cast<double>(count) / 255.0;
}

}  // namespace

std::array<std::uint16_t, kRegisterCount> encode(const Request& r) {
  const auto action =
      static_cast<std::uint8_t>((r.activate ? 0x01 : 0) | (r.go_to ? 0x08 : 0) |
                                (r.auto_release ? 0x10 : 0) | (r.release_open ? 0x20 : 0));
  return {pack(action, 0), pack(0, r.position), pack(r.speed, r.force)};
}

Expected<Status> decodeStatus(std::span<const std::uint16_t> registers) {
  if (registers.size() != kRegisterCount) {
    return fail(ErrorCode::kParse,
                fmt::format("a Robotiq status is {} registers from 0x{:04X}, got {}",
                            kRegisterCount, kStatusAddress, registers.size()));
  }
  const std::uint8_t status = highByte(registers[0]);
  const std::uint8_t faults = highByte(registers[1]);
  Status s;
  s.activated = (status & 0x01) != 0;
  s.go_to = (status & 0x08) != 0;
  s.activation = static_cast<std::uint8_t>((status >> 4) & 0x03);
  s.object = static_cast<std::uint8_t>((status >> 6) & 0x03);
  s.fault = static_cast<std::uint8_t>(faults & 0x0F);
  s.controller_fault = static_cast<std::uint8_t>(faults >> 4);
  s.position_echo = lowByte(registers[1]);
  s.position = highByte(registers[2]);
  s.current = lowByte(registers[2]);
  return s;
}

std::string_view faultName(std::uint8_t gflt) {
  switch (gflt) {
    case fault::kNone:
      return "no fault";
    case fault::kActionDelayed:
      return "action delayed: the activation must complete first";
    case fault::kActivationBitNotSet:
      return "the activation bit must be set before an action";
    case fault::kOverTemperature:
      return "maximum operating temperature exceeded; let the gripper cool down";
    case fault::kNoCommunication:
      return "no communication for at least 1 s";
    case fault::kUnderVoltage:
      return "supply under the minimum operating voltage";
    case fault::kAutoReleaseInProgress:
      return "automatic release in progress";
    case fault::kInternal:
      return "internal fault; contact the vendor's support";
    case fault::kActivationFault:
      return "activation fault; check that nothing blocks the fingers";
    case fault::kOvercurrent:
      return "overcurrent triggered";
    case fault::kAutoReleaseCompleted:
      return "automatic release completed";
    default:
      return "undocumented fault code";
  }
}

std::string describeFault(const Status& status) {
  std::string text;
  if (status.fault != fault::kNone) {
    text = fmt::format("gFLT 0x{:02X} ({})", status.fault, faultName(status.fault));
  }
  if (status.controller_fault != 0) {
    if (!text.empty()) text += ", ";
    text += fmt::format("controller fault kFLT 0x{:X}", status.controller_fault);
  }
  return text;
}

std::uint8_t forceToCount(double force_n) { return toCount(force_n, kMinForce_n, kMaxForce_n); }
double countToForce_n(std::uint8_t count) { return fromCount(count, kMinForce_n, kMaxForce_n); }

std::uint8_t speedToCount(double speed_m_s) {
  return toCount(speed_m_s, kMinSpeed_m_s, kMaxSpeed_m_s);
}
double countToSpeed_m_s(std::uint8_t count) {
  return fromCount(count, kMinSpeed_m_s, kMaxSpeed_m_s);
}

// Position counts run the other way from widths: 0 is open (kStroke_m), 255 closed (0 m).
std::uint8_t widthToCount(double width_m) {
  return static_cast<std::uint8_t>(255 - toCount(width_m, 0.0, kStroke_m));
}
double countToWidth_m(std::uint8_t count) {
  return fromCount(static_cast<std::uint8_t>(255 - count), 0.0, kStroke_m);
}

}  // namespace rfgrasp::drivers::robotiq
