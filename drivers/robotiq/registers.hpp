#pragma once
// The Robotiq 2F-85's Modbus register map (2F-85 & 2F-140 instruction manual, "Gripper Register
// Mapping") and the unit conversions of its request bytes. Pure: no I/O, no state.
//
// The robot writes 6 request bytes from register 0x03E8 and reads 6 status bytes from register
// 0x07D0. Bytes pack big-endian into 16-bit registers: register k = byte(2k) << 8 | byte(2k+1).

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "core/common/error.hpp"

namespace rfgrasp::drivers::robotiq {

/// First request (robot output) register: ACTION REQUEST, reserved, reserved, rPR, rSP, rFR.
inline constexpr std::uint16_t kRequestAddress = 0x03E8;
/// First status (robot input) register: STATUS, reserved, FAULT, gPR, gPO, gCU.
inline constexpr std::uint16_t kStatusAddress = 0x07D0;
/// Registers the driver reads or writes at either address (6 bytes).
inline constexpr int kRegisterCount = 3;
/// The gripper's factory Modbus unit (slave) id.
inline constexpr int kDefaultUnitId = 9;

/// The manual's ranges for the 2F-85: stroke, grip force and finger speed.
inline constexpr double kStroke_m = 0.085;
inline constexpr double kMinForce_n = 20.0, kMaxForce_n = 235.0;
inline constexpr double kMinSpeed_m_s = 0.02, kMaxSpeed_m_s = 0.15;

/// gSTA, the activation status (bits 4-5 of the status byte); 2 is not used by the gripper.
enum class Activation : std::uint8_t { kReset = 0, kInProgress = 1, kComplete = 3 };

/// gOBJ, the object detection status (bits 6-7 of the status byte); valid while gGTO is 1.
enum class ObjectStatus : std::uint8_t {
  kMoving = 0,          ///< fingers are moving toward the requested position
  kContactOpening = 1,  ///< fingers stopped on an object while opening
  kContactClosing = 2,  ///< fingers stopped on an object while closing
  kAtRequested = 3,     ///< fingers are at the requested position, no object
};

/// gFLT codes (low nibble of the FAULT STATUS byte) that the manual documents.
namespace fault {
inline constexpr std::uint8_t kNone = 0x00;
inline constexpr std::uint8_t kActionDelayed = 0x05;
inline constexpr std::uint8_t kActivationBitNotSet = 0x07;
inline constexpr std::uint8_t kOverTemperature = 0x08;
inline constexpr std::uint8_t kNoCommunication = 0x09;
inline constexpr std::uint8_t kUnderVoltage = 0x0A;
inline constexpr std::uint8_t kAutoReleaseInProgress = 0x0B;
inline constexpr std::uint8_t kInternal = 0x0C;
inline constexpr std::uint8_t kActivationFault = 0x0D;
inline constexpr std::uint8_t kOvercurrent = 0x0E;
inline constexpr std::uint8_t kAutoReleaseCompleted = 0x0F;
}  // namespace fault

/// What the robot asks for: the ACTION REQUEST bits and the position, speed and force bytes.
struct Request {
  bool activate = false;      ///< rACT: 0 resets the gripper (and clears faults), 1 activates it
  bool go_to = false;         ///< rGTO: move to the requested position
  bool auto_release = false;  ///< rATR: slow emergency release of the fingers
  bool release_open = false;  ///< rARD: release direction, 1 = opening, 0 = closing
  std::uint8_t position = 0;  ///< rPR: 0 = fully open, 255 = fully closed
  std::uint8_t speed = 0;     ///< rSP: 0 = slowest, 255 = fastest
  std::uint8_t force = 0;     ///< rFR: 0 = least force, 255 = most
  friend bool operator==(const Request&, const Request&) = default;
};

/// The request as the 3 registers to write at kRequestAddress (reserved bytes are 0).
std::array<std::uint16_t, kRegisterCount> encode(const Request& request);

/// What the gripper reports, byte by byte.
struct Status {
  bool activated = false;             ///< gACT: echo of rACT
  bool go_to = false;                 ///< gGTO: echo of rGTO
  std::uint8_t activation = 0;        ///< gSTA, 0..3 (see Activation)
  std::uint8_t object = 0;            ///< gOBJ, 0..3 (see ObjectStatus)
  std::uint8_t fault = 0;             ///< gFLT, the low nibble of the FAULT STATUS byte
  std::uint8_t controller_fault = 0;  ///< kFLT, the high nibble: the controller's own code
  std::uint8_t position_echo = 0;     ///< gPR: the rPR the gripper is acting on
  std::uint8_t position = 0;          ///< gPO: the fingers' actual position, 0..255
  std::uint8_t current = 0;           ///< gCU: motor current, about 10 mA per count

  [[nodiscard]] bool activationComplete() const {
    return activation == static_cast<std::uint8_t>(Activation::kComplete);
  }
  [[nodiscard]] ObjectStatus objectStatus() const { return static_cast<ObjectStatus>(object); }
  /// Motor current in amperes (the manual's scale, 10 mA per count).
  [[nodiscard]] double current_a() const { return current / 100.0; }
  friend bool operator==(const Status&, const Status&) = default;
};

/// The status from the registers read at kStatusAddress; kParse unless exactly kRegisterCount.
Expected<Status> decodeStatus(std::span<const std::uint16_t> registers);

/// The manual's meaning of a gFLT code in words ("overcurrent triggered"); codes the manual does
/// not document read "undocumented fault code".
std::string_view faultName(std::uint8_t gflt);

/// A sentence for the operator naming the status's fault: "gFLT 0x0E (overcurrent triggered)",
/// followed by the controller's kFLT code when it is not 0. Empty when gFLT and kFLT are 0.
std::string describeFault(const Status& status);

// Unit conversions. The manual gives only the ranges at 0 and 255; in between these are linear
// approximations, which is what the gripper's own documentation suggests but does not promise.
// Inputs outside the range (and NaN) clamp to the nearest end (NaN to the low one).

/// Grip force byte rFR for a force in newtons: 20 N at 0 up to 235 N at 255.
std::uint8_t forceToCount(double force_n);
/// The force in newtons that an rFR byte requests.
double countToForce_n(std::uint8_t count);
/// Speed byte rSP for a finger speed in m/s: 20 mm/s at 0 up to 150 mm/s at 255.
std::uint8_t speedToCount(double speed_m_s);
/// The finger speed in m/s that an rSP byte requests.
double countToSpeed_m_s(std::uint8_t count);
/// Position byte for a finger opening: 85 mm (open) at 0 down to 0 mm (closed) at 255.
std::uint8_t widthToCount(double width_m);
/// The finger opening for a position byte (gPO or rPR). What a real gripper reads at either end
/// depends on its fingers' calibration (the manual's example shows an open gripper at 13, its
/// software limit, not 0; closed fingers stop short of 255), so widths are approximate.
double countToWidth_m(std::uint8_t count);

}  // namespace rfgrasp::drivers::robotiq
