// The Robotiq 2F-85 driver's register decoding and unit conversions: whatever words a gripper or
// a broken link hands back, decoding gives a status or an error (never undefined behaviour), the
// fields stay within their bit widths, and the conversions stay within the manual's ranges.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "drivers/robotiq/registers.hpp"

namespace {

void check(bool ok) {
  if (!ok) __builtin_trap();
}

void checkConversions(double value) {
  using namespace rfgrasp::drivers::robotiq;
  const std::uint8_t f = forceToCount(value);
  const double force_n = countToForce_n(f);
  check(force_n >= kMinForce_n && force_n <= kMaxForce_n && forceToCount(force_n) == f);
  const std::uint8_t s = speedToCount(value);
  const double speed_m_s = countToSpeed_m_s(s);
  check(speed_m_s >= kMinSpeed_m_s && speed_m_s <= kMaxSpeed_m_s && speedToCount(speed_m_s) == s);
  const std::uint8_t w = widthToCount(value);
  const double width_m = countToWidth_m(w);
  check(width_m >= 0.0 && width_m <= kStroke_m && widthToCount(width_m) == w);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rfgrasp::drivers::robotiq;
  // Big-endian words, as Modbus carries registers.
  std::vector<std::uint16_t> words(size / 2);
  for (std::size_t i = 0; i < words.size(); ++i) {
    words[i] = static_cast<std::uint16_t>(data[2 * i] << 8 | data[2 * i + 1]);
  }
  const auto status = decodeStatus(words);
  check(status.has_value() == (words.size() == static_cast<std::size_t>(kRegisterCount)));
  if (status) {
    check(status->activation <= 3 && status->object <= 3);
    check(status->fault <= 0x0F && status->controller_fault <= 0x0F);
    check(!faultName(status->fault).empty());
    const bool faulted = status->fault != 0 || status->controller_fault != 0;
    check(describeFault(*status).empty() == !faulted);
    const double width_m = countToWidth_m(status->position);
    check(width_m >= 0.0 && width_m <= kStroke_m);
    check(status->current_a() >= 0.0 && status->current_a() <= 2.55);
  } else {
    check(!status.error().message.empty());
  }
  // Any 8 bytes as a double (NaN, infinities and denormals included) through the conversions.
  for (std::size_t at = 0; at + sizeof(double) <= size; at += sizeof(double)) {
    double value = 0.0;
    std::memcpy(&value, data + at, sizeof value);
    checkConversions(value);
  }
  // A request from the first bytes: reserved bytes always encode as 0.
  if (size >= 4) {
    Request r;
    r.activate = (data[0] & 0x01) != 0;
    r.go_to = (data[0] & 0x08) != 0;
    r.auto_release = (data[0] & 0x10) != 0;
    r.release_open = (data[0] & 0x20) != 0;
    r.position = data[1];
    r.speed = data[2];
    r.force = data[3];
    const auto regs = encode(r);
    check((regs[0] & 0xC6FF) == 0 && (regs[1] >> 8) == 0);
    check((regs[1] & 0xFF) == r.position && (regs[2] >> 8) == r.speed &&
          (regs[2] & 0xFF) == r.force);
  }
  return 0;
}
