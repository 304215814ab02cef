#pragma once
// The RTDE field names the emulator knows, with the types UR's RTDE guide gives them, and their
// encoding from (outputs) and decoding into (inputs) the controller's state. A name outside
// this table is answered NOT_FOUND, as the controller answers an unknown one.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "sim/ur_emulator/byte_codec.hpp"
#include "sim/ur_emulator/ur_types.hpp"

namespace rfgrasp::sim {

enum class RtdeType {
  kBool,
  kUint8,
  kUint32,
  kUint64,
  kInt32,
  kDouble,
  kVector3d,
  kVector6d,
  kVector6Int32,
  kVector6Uint32,
};

/// "BOOL", "UINT8", ..., "VECTOR6UINT32" as the setup replies spell them.
std::string_view rtdeTypeName(RtdeType type);
/// Encoded size in bytes.
std::size_t rtdeTypeSize(RtdeType type);

/// One field of a recipe: its name, type and where its value lives.
struct RtdeField {
  enum class Source {
    kTimestamp,
    kTargetQ,
    kTargetQd,
    kActualQ,
    kActualQd,
    kActualTcpPose,
    kTargetTcpPose,
    kRobotMode,
    kJointMode,
    kSafetyMode,
    kSafetyStatusBits,
    kRuntimeState,
    kRobotStatusBits,
    kSpeedScaling,
    kTargetSpeedFraction,
    kInputInt,      ///< input_int_register_<index>
    kInputDouble,   ///< input_double_register_<index>
    kInputBit,      ///< input_bit_register_<index>
    kInputBitWord,  ///< input_bit_registers0_to_31 (index 0) / 32_to_63 (index 1)
    kOutputInt,
    kOutputDouble,
    kOutputBit,
    kOutputBitWord,
  };
  std::string name;
  RtdeType type = RtdeType::kDouble;
  Source source = Source::kTimestamp;
  int index = 0;
};

/// A field a client may subscribe to (state, output registers, and the input registers, which
/// the guide lists as outputs too); empty for an unknown name.
std::optional<RtdeField> rtdeOutputField(std::string_view name);
/// A field a client may write: input_int_register_0..47, input_double_register_0..47,
/// input_bit_register_64..127, input_bit_registers0_to_31 and 32_to_63.
std::optional<RtdeField> rtdeInputField(std::string_view name);

/// Appends the field's current value.
void encodeRtdeField(const RtdeField& field, const UrControllerState& state, ByteWriter& out);
/// Reads the field's value from `in` into the registers.
void decodeRtdeInput(const RtdeField& field, ByteReader& in, UrRegisters& registers);

}  // namespace rfgrasp::sim
