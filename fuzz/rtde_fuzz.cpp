// RTDE from a hostile or broken controller: any byte stream cut into packets, and every packet
// decoded as each reply the driver expects. Nothing may crash, read out of bounds or hang; what
// decodes as a data package encodes back to the same bytes.
#include <cstddef>
#include <cstdint>
#include <span>

#include "drivers/ur/rtde_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rfgrasp::drivers::ur::rtde;
  // The driver's output recipe: timestamp, q, qd, tcp pose, three modes, one register.
  const Recipe recipe{1,
                      {"timestamp", "actual_q", "actual_qd", "actual_TCP_pose", "robot_mode",
                       "safety_mode", "safety_status_bits", "runtime_state", "echo"},
                      {FieldType::kDouble, FieldType::kVector6d, FieldType::kVector6d,
                       FieldType::kVector6d, FieldType::kInt32, FieldType::kInt32,
                       FieldType::kUint32, FieldType::kUint32, FieldType::kInt32}};
  Framer framer;
  // Feed in two pieces, as a socket might deliver them.
  const std::size_t half = size / 2;
  framer.append(std::span(data, half));
  for (int piece = 0; piece < 2; ++piece) {
    while (true) {
      auto p = framer.next();
      if (!p || !*p) break;
      const auto& payload = (*p)->payload;
      (void)decodeTextMessage(payload);
      (void)decodeControllerVersion(payload);
      (void)decodeAccepted(payload, "fuzz");
      (void)decodeSetupReply(payload, recipe.names, "outputs");
      if (auto values = decodeDataPackage(payload, recipe)) {
        auto again = dataPackage(recipe, *values);
        if (!again || *again != payload) __builtin_trap();
      }
    }
    if (piece == 0) framer.append(std::span(data + half, size - half));
  }
  return 0;
}
