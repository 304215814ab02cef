#pragma once
// The Real-Time Data Exchange protocol of UR controllers (protocol version 2), as UR's RTDE
// guide specifies it: packets of a big-endian uint16 size (header included), a uint8 type and a
// payload; recipes of named, typed fields agreed at setup; data packages that carry a recipe's
// id and its fields in order. Pure encoding and decoding: no I/O. Every decoder checks sizes
// against what the packet says and returns an error naming what is wrong, never reads past the
// bytes it was given.

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/common/error.hpp"

namespace rfgrasp::drivers::ur::rtde {

inline constexpr std::uint16_t kProtocolVersion = 2;
inline constexpr std::size_t kHeaderBytes = 3;

/// Packet types (the ASCII letters of the guide).
enum class Type : std::uint8_t {
  kRequestProtocolVersion = 'V',
  kGetUrControlVersion = 'v',
  kTextMessage = 'M',
  kDataPackage = 'U',
  kSetupOutputs = 'O',
  kSetupInputs = 'I',
  kStart = 'S',
  kPause = 'P',
};

struct Packet {
  std::uint8_t type = 0;
  std::vector<std::uint8_t> payload;
};

/// A packet's bytes: header, then payload. Payloads over 65532 bytes are an invariant failure.
std::vector<std::uint8_t> frame(Type type, std::span<const std::uint8_t> payload);

/// Cuts a byte stream into packets. A header whose size is below 3 bytes or whose type is not
/// one of the guide's is an error (the stream cannot be resynchronised: reconnect).
class Framer {
 public:
  void append(std::span<const std::uint8_t> bytes);
  /// The next complete packet, nothing while one is incomplete, or an error.
  Expected<std::optional<Packet>> next();
  [[nodiscard]] std::size_t buffered() const { return buffer_.size() - start_; }

 private:
  std::vector<std::uint8_t> buffer_;
  std::size_t start_ = 0;
};

/// Field types of a recipe, as the controller names them in its setup replies.
enum class FieldType {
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
std::optional<FieldType> fieldTypeFromName(std::string_view name);
std::size_t fieldBytes(FieldType type);

using Value = std::variant<bool, std::uint8_t, std::uint32_t, std::uint64_t, std::int32_t, double,
                           std::array<double, 3>, std::array<double, 6>,
                           std::array<std::int32_t, 6>, std::array<std::uint32_t, 6>>;

/// A recipe the controller accepted: its id and its fields' names and types.
struct Recipe {
  std::uint8_t id = 0;
  std::vector<std::string> names;
  std::vector<FieldType> types;
  [[nodiscard]] std::size_t payloadBytes() const;  ///< id byte included
  /// Index of a field by name (an invariant failure when absent: the driver asked for it).
  [[nodiscard]] std::size_t index(std::string_view name) const;
};

struct ControllerVersion {
  std::uint32_t major = 0, minor = 0, bugfix = 0, build = 0;
};

struct TextMessage {
  std::string message, source;
  enum class Level : std::uint8_t {
    kException = 0,
    kError = 1,
    kWarning = 2,
    kInfo = 3
  } level = Level::kInfo;
};
const char* toString(TextMessage::Level level);

// Requests (client to controller): payloads, to be framed with their type.
std::vector<std::uint8_t> protocolVersionRequest(std::uint16_t version);
std::vector<std::uint8_t> setupOutputsRequest(double frequency_hz,
                                              const std::vector<std::string>& names);
std::vector<std::uint8_t> setupInputsRequest(const std::vector<std::string>& names);
/// An input data package's payload: the recipe id, then `values` in the recipe's types.
Expected<std::vector<std::uint8_t>> dataPackage(const Recipe& recipe,
                                                std::span<const Value> values);

// Replies (controller to client).
/// The one-byte "accepted" of protocol version, start and pause replies.
Expected<bool> decodeAccepted(std::span<const std::uint8_t> payload, std::string_view what);
Expected<ControllerVersion> decodeControllerVersion(std::span<const std::uint8_t> payload);
/// A setup reply for the fields `names`: the recipe, or an error naming each field the
/// controller does not know (NOT_FOUND) or another client holds (IN_USE).
Expected<Recipe> decodeSetupReply(std::span<const std::uint8_t> payload,
                                  const std::vector<std::string>& names, std::string_view what);
Expected<TextMessage> decodeTextMessage(std::span<const std::uint8_t> payload);
/// A data package of `recipe`: its values, in order.
Expected<std::vector<Value>> decodeDataPackage(std::span<const std::uint8_t> payload,
                                               const Recipe& recipe);

}  // namespace rfgrasp::drivers::ur::rtde
