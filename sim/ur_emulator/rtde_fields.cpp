#include "sim/ur_emulator/rtde_fields.hpp"

#include <array>
#include <charconv>

namespace rfgrasp::sim {
namespace {

using Source = RtdeField::Source;

struct Named {
  std::string_view name;
  RtdeType type;
  Source source;
};

constexpr std::array<Named, 16> kStateOutputs = {{
    {"timestamp", RtdeType::kDouble, Source::kTimestamp},
    {"target_q", RtdeType::kVector6d, Source::kTargetQ},
    {"target_qd", RtdeType::kVector6d, Source::kTargetQd},
    {"actual_q", RtdeType::kVector6d, Source::kActualQ},
    {"actual_qd", RtdeType::kVector6d, Source::kActualQd},
    {"actual_TCP_pose", RtdeType::kVector6d, Source::kActualTcpPose},
    {"target_TCP_pose", RtdeType::kVector6d, Source::kTargetTcpPose},
    {"robot_mode", RtdeType::kInt32, Source::kRobotMode},
    {"joint_mode", RtdeType::kVector6Int32, Source::kJointMode},
    {"safety_mode", RtdeType::kInt32, Source::kSafetyMode},
    {"safety_status", RtdeType::kInt32, Source::kSafetyMode},
    {"safety_status_bits", RtdeType::kUint32, Source::kSafetyStatusBits},
    {"runtime_state", RtdeType::kUint32, Source::kRuntimeState},
    {"robot_status_bits", RtdeType::kUint32, Source::kRobotStatusBits},
    {"speed_scaling", RtdeType::kDouble, Source::kSpeedScaling},
    {"target_speed_fraction", RtdeType::kDouble, Source::kTargetSpeedFraction},
}};

/// `name` = prefix + a decimal in [lo, hi] without sign or leading zeros.
std::optional<int> indexed(std::string_view name, std::string_view prefix, int lo, int hi) {
  if (!name.starts_with(prefix)) return std::nullopt;
  const std::string_view digits = name.substr(prefix.size());
  if (digits.empty() || digits.size() > 3 || (digits.size() > 1 && digits[0] == '0')) {
    return std::nullopt;
  }
  int v = 0;
  auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (ec != std::errc() || end != digits.data() + digits.size() || v < lo || v > hi) {
    return std::nullopt;
  }
  return v;
}

/// The register fields under `dir` ("input" or "output").
std::optional<RtdeField> registerField(std::string_view name, std::string_view dir) {
  const bool in = dir == "input";
  const std::string d(dir);
  const int last = UrRegisters::kCount - 1;
  if (auto i = indexed(name, d + "_int_register_", 0, last)) {
    return RtdeField{std::string(name), RtdeType::kInt32,
                     in ? Source::kInputInt : Source::kOutputInt, *i};
  }
  if (auto i = indexed(name, d + "_double_register_", 0, last)) {
    return RtdeField{std::string(name), RtdeType::kDouble,
                     in ? Source::kInputDouble : Source::kOutputDouble, *i};
  }
  if (auto i = indexed(name, d + "_bit_register_", 64, UrRegisters::kBitCount - 1)) {
    return RtdeField{std::string(name), RtdeType::kBool,
                     in ? Source::kInputBit : Source::kOutputBit, *i};
  }
  const Source word = in ? Source::kInputBitWord : Source::kOutputBitWord;
  if (name == d + "_bit_registers0_to_31") {
    return RtdeField{std::string(name), RtdeType::kUint32, word, 0};
  }
  if (name == d + "_bit_registers32_to_63") {
    return RtdeField{std::string(name), RtdeType::kUint32, word, 1};
  }
  return std::nullopt;
}

void vector6(const JointVector& v, ByteWriter& out) {
  for (int i = 0; i < 6; ++i) out.f64(v[i]);
}

std::uint32_t bitWord(const std::bitset<UrRegisters::kBitCount>& bits, int word) {
  std::uint32_t v = 0;
  for (int b = 0; b < 32; ++b) {
    if (bits[static_cast<std::size_t>(32 * word + b)]) v |= 1u << b;
  }
  return v;
}

}  // namespace

std::string_view rtdeTypeName(RtdeType type) {
  switch (type) {
    case RtdeType::kBool:
      return "BOOL";
    case RtdeType::kUint8:
      return "UINT8";
    case RtdeType::kUint32:
      return "UINT32";
    case RtdeType::kUint64:
      return "UINT64";
    case RtdeType::kInt32:
      return "INT32";
    case RtdeType::kDouble:
      return "DOUBLE";
    case RtdeType::kVector3d:
      return "VECTOR3D";
    case RtdeType::kVector6d:
      return "VECTOR6D";
    case RtdeType::kVector6Int32:
      return "VECTOR6INT32";
    case RtdeType::kVector6Uint32:
      return "VECTOR6UINT32";
  }
  return "?";
}

std::size_t rtdeTypeSize(RtdeType type) {
  switch (type) {
    case RtdeType::kBool:
    case RtdeType::kUint8:
      return 1;
    case RtdeType::kUint32:
    case RtdeType::kInt32:
      return 4;
    case RtdeType::kUint64:
    case RtdeType::kDouble:
      return 8;
    case RtdeType::kVector3d:
      return 24;
    case RtdeType::kVector6d:
      return 48;
    case RtdeType::kVector6Int32:
    case RtdeType::kVector6Uint32:
      return 24;
  }
  return 0;
}

std::optional<RtdeField> rtdeOutputField(std::string_view name) {
  for (const Named& n : kStateOutputs) {
    if (n.name == name) return RtdeField{std::string(name), n.type, n.source, 0};
  }
  if (auto f = registerField(name, "output")) return f;
  return registerField(name, "input");
}

std::optional<RtdeField> rtdeInputField(std::string_view name) {
  return registerField(name, "input");
}

void encodeRtdeField(const RtdeField& f, const UrControllerState& s, ByteWriter& out) {
  const UrRegisters& r = s.registers;
  const auto i = static_cast<std::size_t>(f.index);
  switch (f.source) {
    case Source::kTimestamp:
      return out.f64(s.timestamp_s);
    case Source::kTargetQ:
      return vector6(s.target_q, out);
    case Source::kTargetQd:
      return vector6(s.target_qd, out);
    case Source::kActualQ:
      return vector6(s.actual_q, out);
    case Source::kActualQd:
      return vector6(s.actual_qd, out);
    case Source::kActualTcpPose:
      for (double v : s.actual_tcp_pose) out.f64(v);
      return;
    case Source::kTargetTcpPose:
      for (double v : s.target_tcp_pose) out.f64(v);
      return;
    case Source::kRobotMode:
      return out.i32(static_cast<std::int32_t>(s.robot_mode));
    case Source::kJointMode:
      for (std::int32_t m : s.joint_mode) out.i32(m);
      return;
    case Source::kSafetyMode:
      return out.i32(static_cast<std::int32_t>(s.safety_mode));
    case Source::kSafetyStatusBits:
      return out.u32(safetyStatusBits(s.safety_mode));
    case Source::kRuntimeState:
      return out.u32(static_cast<std::uint32_t>(s.runtime_state));
    case Source::kRobotStatusBits:
      return out.u32(s.robot_status_bits);
    case Source::kSpeedScaling:
      return out.f64(s.speed_scaling);
    case Source::kTargetSpeedFraction:
      return out.f64(s.target_speed_fraction);
    case Source::kInputInt:
      return out.i32(r.input_int[i]);
    case Source::kInputDouble:
      return out.f64(r.input_double[i]);
    case Source::kInputBit:
      return out.u8(r.input_bits[i] ? 1 : 0);
    case Source::kInputBitWord:
      return out.u32(bitWord(r.input_bits, f.index));
    case Source::kOutputInt:
      return out.i32(r.output_int[i]);
    case Source::kOutputDouble:
      return out.f64(r.output_double[i]);
    case Source::kOutputBit:
      return out.u8(r.output_bits[i] ? 1 : 0);
    case Source::kOutputBitWord:
      return out.u32(bitWord(r.output_bits, f.index));
  }
}

void decodeRtdeInput(const RtdeField& f, ByteReader& in, UrRegisters& r) {
  const auto i = static_cast<std::size_t>(f.index);
  switch (f.source) {
    case Source::kInputInt:
      r.input_int[i] = in.i32();
      return;
    case Source::kInputDouble:
      r.input_double[i] = in.f64();
      return;
    case Source::kInputBit:
      r.input_bits[i] = in.u8() != 0;
      return;
    case Source::kInputBitWord: {
      const std::uint32_t v = in.u32();
      for (int b = 0; b < 32; ++b) {
        r.input_bits[static_cast<std::size_t>(32 * f.index + b)] = ((v >> b) & 1u) != 0;
      }
      return;
    }
    default:
      (void)in.bytes(rtdeTypeSize(f.type));  // not an input: never in an input recipe
      return;
  }
}

}  // namespace rfgrasp::sim
