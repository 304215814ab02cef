#include "drivers/ur/rtde_protocol.hpp"

#include <fmt/format.h>

#include <bit>
#include <cstring>

#include "core/common/error.hpp"

namespace rfgrasp::drivers::ur::rtde {

namespace {

// Big-endian writing and bounds-checked reading.
struct Writer {
  std::vector<std::uint8_t> out;
  template <typename T>
  void put(T v) {
    using U = std::conditional_t<
        sizeof(T) == 8, std::uint64_t,
        std::conditional_t<sizeof(T) == 4, std::uint32_t,
                           std::conditional_t<sizeof(T) == 2, std::uint16_t, std::uint8_t>>>;
    const U u = std::bit_cast<U>(v);
    for (int i = sizeof(U) - 1; i >= 0; --i) out.push_back(static_cast<std::uint8_t>(u >> (8 * i)));
  }
  void text(std::string_view s) { out.insert(out.end(), s.begin(), s.end()); }
};

struct Reader {
  std::span<const std::uint8_t> in;
  std::size_t at = 0;
  [[nodiscard]] std::size_t left() const { return in.size() - at; }
  template <typename T>
  T get() {
    using U = std::conditional_t<
        sizeof(T) == 8, std::uint64_t,
        std::conditional_t<sizeof(T) == 4, std::uint32_t,
                           std::conditional_t<sizeof(T) == 2, std::uint16_t, std::uint8_t>>>;
    RFGRASP_CHECK(left() >= sizeof(U), "RTDE reader overrun (sizes are checked before reading)");
    U u = 0;
    for (std::size_t i = 0; i < sizeof(U); ++i) u = static_cast<U>((u << 8) | in[at++]);
    return std::bit_cast<T>(u);
  }
};

std::vector<std::string> splitCommas(std::string_view s) {
  std::vector<std::string> out;
  std::size_t from = 0;
  while (from <= s.size()) {
    const std::size_t comma = s.find(',', from);
    const std::size_t to = comma == std::string_view::npos ? s.size() : comma;
    out.emplace_back(s.substr(from, to - from));
    if (comma == std::string_view::npos) break;
    from = comma + 1;
  }
  return out;
}

std::string joinCommas(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ",") + n;
  return s;
}

template <typename T, std::size_t N>
std::array<T, N> getArray(Reader& r) {
  std::array<T, N> a{};
  for (auto& x : a) x = r.get<T>();
  return a;
}

}  // namespace

std::vector<std::uint8_t> frame(Type type, std::span<const std::uint8_t> payload) {
  RFGRASP_CHECK(payload.size() + kHeaderBytes <= 0xFFFF, "RTDE payload too large");
  Writer w;
  w.put(static_cast<std::uint16_t>(payload.size() + kHeaderBytes));
  w.put(static_cast<std::uint8_t>(type));
  w.out.insert(w.out.end(), payload.begin(), payload.end());
  return w.out;
}

void Framer::append(std::span<const std::uint8_t> bytes) {
  if (start_ > 0 && start_ == buffer_.size()) {
    buffer_.clear();
    start_ = 0;
  } else if (start_ > 65536) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<long>(start_));
    start_ = 0;
  }
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

Expected<std::optional<Packet>> Framer::next() {
  if (buffered() < kHeaderBytes) return std::nullopt;
  const std::size_t size = (std::size_t{buffer_[start_]} << 8) | buffer_[start_ + 1];
  const std::uint8_t type = buffer_[start_ + 2];
  if (size < kHeaderBytes) {
    return fail(ErrorCode::kParse,
                fmt::format("RTDE packet header says {} bytes, less than the header itself", size));
  }
  switch (static_cast<Type>(type)) {
    case Type::kRequestProtocolVersion:
    case Type::kGetUrControlVersion:
    case Type::kTextMessage:
    case Type::kDataPackage:
    case Type::kSetupOutputs:
    case Type::kSetupInputs:
    case Type::kStart:
    case Type::kPause:
      break;
    default:
      return fail(ErrorCode::kParse, fmt::format("RTDE packet of unknown type {} ({} bytes)",
                                                 static_cast<int>(type), size));
  }
  if (buffered() < size) return std::nullopt;
  Packet p;
  p.type = type;
  p.payload.assign(buffer_.begin() + static_cast<long>(start_ + kHeaderBytes),
                   buffer_.begin() + static_cast<long>(start_ + size));
  start_ += size;
  return p;
}

std::optional<FieldType> fieldTypeFromName(std::string_view name) {
  static constexpr std::pair<std::string_view, FieldType> kNames[] = {
      {"BOOL", FieldType::kBool},
      {"UINT8", FieldType::kUint8},
      {"UINT32", FieldType::kUint32},
      {"UINT64", FieldType::kUint64},
      {"INT32", FieldType::kInt32},
      {"DOUBLE", FieldType::kDouble},
      {"VECTOR3D", FieldType::kVector3d},
      {"VECTOR6D", FieldType::kVector6d},
      {"VECTOR6INT32", FieldType::kVector6Int32},
      {"VECTOR6UINT32", FieldType::kVector6Uint32}};
  for (const auto& [n, t] : kNames) {
    if (n == name) return t;
  }
  return std::nullopt;
}

std::size_t fieldBytes(FieldType type) {
  switch (type) {
    case FieldType::kBool:
    case FieldType::kUint8:
      return 1;
    case FieldType::kUint32:
    case FieldType::kInt32:
      return 4;
    case FieldType::kUint64:
    case FieldType::kDouble:
      return 8;
    case FieldType::kVector3d:
      return 24;
    case FieldType::kVector6d:
      return 48;
    case FieldType::kVector6Int32:
    case FieldType::kVector6Uint32:
      return 24;
  }
  return 0;
}

std::size_t Recipe::payloadBytes() const {
  std::size_t n = 1;
  for (FieldType t : types) n += fieldBytes(t);
  return n;
}

std::size_t Recipe::index(std::string_view name) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return i;
  }
  RFGRASP_CHECK(false, "RTDE recipe lacks a field the driver set up");
  return 0;
}

const char* toString(TextMessage::Level level) {
  switch (level) {
    case TextMessage::Level::kException:
      return "exception";
    case TextMessage::Level::kError:
      return "error";
    case TextMessage::Level::kWarning:
      return "warning";
    case TextMessage::Level::kInfo:
      return "info";
  }
  return "info";
}

std::vector<std::uint8_t> protocolVersionRequest(std::uint16_t version) {
  Writer w;
  w.put(version);
  return w.out;
}

std::vector<std::uint8_t> setupOutputsRequest(double frequency_hz,
                                              const std::vector<std::string>& names) {
  Writer w;
  w.put(frequency_hz);
  w.text(joinCommas(names));
  return w.out;
}

std::vector<std::uint8_t> setupInputsRequest(const std::vector<std::string>& names) {
  Writer w;
  w.text(joinCommas(names));
  return w.out;
}

Expected<std::vector<std::uint8_t>> dataPackage(const Recipe& recipe,
                                                std::span<const Value> values) {
  if (values.size() != recipe.types.size()) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("RTDE input recipe {} has {} fields, got {} values", recipe.id,
                            recipe.types.size(), values.size()));
  }
  Writer w;
  w.put(recipe.id);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const Value& v = values[i];
    bool ok = true;
    switch (recipe.types[i]) {
      case FieldType::kBool:
        ok = std::holds_alternative<bool>(v);
        if (ok) w.put(static_cast<std::uint8_t>(std::get<bool>(v) ? 1 : 0));
        break;
      case FieldType::kUint8:
        ok = std::holds_alternative<std::uint8_t>(v);
        if (ok) w.put(std::get<std::uint8_t>(v));
        break;
      case FieldType::kUint32:
        ok = std::holds_alternative<std::uint32_t>(v);
        if (ok) w.put(std::get<std::uint32_t>(v));
        break;
      case FieldType::kUint64:
        ok = std::holds_alternative<std::uint64_t>(v);
        if (ok) w.put(std::get<std::uint64_t>(v));
        break;
      case FieldType::kInt32:
        ok = std::holds_alternative<std::int32_t>(v);
        if (ok) w.put(std::get<std::int32_t>(v));
        break;
      case FieldType::kDouble:
        ok = std::holds_alternative<double>(v);
        if (ok) w.put(std::get<double>(v));
        break;
      case FieldType::kVector3d:
        ok = std::holds_alternative<std::array<double, 3>>(v);
        if (ok) {
          for (double x : std::get<std::array<double, 3>>(v)) w.put(x);
        }
        break;
      case FieldType::kVector6d:
        ok = std::holds_alternative<std::array<double, 6>>(v);
        if (ok) {
          for (double x : std::get<std::array<double, 6>>(v)) w.put(x);
        }
        break;
      case FieldType::kVector6Int32:
        ok = std::holds_alternative<std::array<std::int32_t, 6>>(v);
        if (ok) {
          for (std::int32_t x : std::get<std::array<std::int32_t, 6>>(v)) w.put(x);
        }
        break;
      case FieldType::kVector6Uint32:
        ok = std::holds_alternative<std::array<std::uint32_t, 6>>(v);
        if (ok) {
          for (std::uint32_t x : std::get<std::array<std::uint32_t, 6>>(v)) w.put(x);
        }
        break;
    }
    if (!ok) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("RTDE input field '{}' has the wrong type", recipe.names[i]));
    }
  }
  return w.out;
}

Expected<bool> decodeAccepted(std::span<const std::uint8_t> payload, std::string_view what) {
  if (payload.size() != 1) {
    return fail(ErrorCode::kParse,
                fmt::format("RTDE reply to {} has {} bytes, expected 1", what, payload.size()));
  }
  return payload[0] != 0;
}

Expected<ControllerVersion> decodeControllerVersion(std::span<const std::uint8_t> payload) {
  if (payload.size() != 16) {
    return fail(
        ErrorCode::kParse,
        fmt::format("RTDE controller version reply has {} bytes, expected 16", payload.size()));
  }
  Reader r{payload};
  ControllerVersion v;
  v.major = r.get<std::uint32_t>();
  v.minor = r.get<std::uint32_t>();
  v.bugfix = r.get<std::uint32_t>();
  v.build = r.get<std::uint32_t>();
  return v;
}

Expected<Recipe> decodeSetupReply(std::span<const std::uint8_t> payload,
                                  const std::vector<std::string>& names, std::string_view what) {
  if (payload.empty()) {
    return fail(ErrorCode::kParse, fmt::format("RTDE reply to {} setup is empty", what));
  }
  Recipe recipe;
  recipe.id = payload[0];
  const std::string_view types(reinterpret_cast<const char*>(payload.data()) + 1,
                               payload.size() - 1);
  const auto type_names = splitCommas(types);
  if (type_names.size() != names.size()) {
    return fail(ErrorCode::kParse,
                fmt::format("RTDE reply to {} setup lists {} types for {} fields: '{}'", what,
                            type_names.size(), names.size(), types));
  }
  std::string refused;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto t = fieldTypeFromName(type_names[i]);
    if (t) {
      recipe.types.push_back(*t);
      continue;
    }
    const std::string why = type_names[i] == "NOT_FOUND" ? "not a field of this controller"
                            : type_names[i] == "IN_USE"  ? "held by another RTDE client"
                                                         : "answered '" + type_names[i] + "'";
    refused += fmt::format("{}{} ({})", refused.empty() ? "" : ", ", names[i], why);
  }
  if (!refused.empty()) {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("the controller refused the RTDE {}: {}", what, refused));
  }
  if (recipe.id == 0) {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("the controller refused the RTDE {} (recipe id 0)", what));
  }
  recipe.names = names;
  return recipe;
}

Expected<TextMessage> decodeTextMessage(std::span<const std::uint8_t> payload) {
  Reader r{payload};
  const auto field = [&](const char* name) -> Expected<std::string> {
    if (r.left() < 1) {
      return fail(ErrorCode::kParse, fmt::format("RTDE text message ends before its {}", name));
    }
    const std::size_t n = r.get<std::uint8_t>();
    if (r.left() < n) {
      return fail(
          ErrorCode::kParse,
          fmt::format("RTDE text message's {} says {} bytes, {} are left", name, n, r.left()));
    }
    std::string s(reinterpret_cast<const char*>(payload.data()) + r.at, n);
    r.at += n;
    return s;
  };
  TextMessage m;
  auto message = field("message");
  if (!message) return std::unexpected(message.error());
  auto source = field("source");
  if (!source) return std::unexpected(source.error());
  if (r.left() != 1) {
    return fail(ErrorCode::kParse, fmt::format("RTDE text message has {} bytes after its source, "
                                               "expected the 1-byte warning level",
                                               r.left()));
  }
  const std::uint8_t level = r.get<std::uint8_t>();
  if (level > 3) {
    return fail(ErrorCode::kParse, fmt::format("RTDE text message level {} is not 0..3", level));
  }
  m.message = std::move(*message);
  m.source = std::move(*source);
  m.level = static_cast<TextMessage::Level>(level);
  return m;
}

Expected<std::vector<Value>> decodeDataPackage(std::span<const std::uint8_t> payload,
                                               const Recipe& recipe) {
  if (payload.size() != recipe.payloadBytes()) {
    return fail(ErrorCode::kParse, fmt::format("RTDE data package has {} bytes, recipe {} needs {}",
                                               payload.size(), recipe.id, recipe.payloadBytes()));
  }
  if (payload[0] != recipe.id) {
    return fail(ErrorCode::kParse,
                fmt::format("RTDE data package of recipe {}, expected {}", payload[0], recipe.id));
  }
  Reader r{payload, 1};
  std::vector<Value> values;
  values.reserve(recipe.types.size());
  for (FieldType t : recipe.types) {
    switch (t) {
      case FieldType::kBool:
        values.emplace_back(r.get<std::uint8_t>() != 0);
        break;
      case FieldType::kUint8:
        values.emplace_back(r.get<std::uint8_t>());
        break;
      case FieldType::kUint32:
        values.emplace_back(r.get<std::uint32_t>());
        break;
      case FieldType::kUint64:
        values.emplace_back(r.get<std::uint64_t>());
        break;
      case FieldType::kInt32:
        values.emplace_back(r.get<std::int32_t>());
        break;
      case FieldType::kDouble:
        values.emplace_back(r.get<double>());
        break;
      case FieldType::kVector3d:
        values.emplace_back(getArray<double, 3>(r));
        break;
      case FieldType::kVector6d:
        values.emplace_back(getArray<double, 6>(r));
        break;
      case FieldType::kVector6Int32:
        values.emplace_back(getArray<std::int32_t, 6>(r));
        break;
      case FieldType::kVector6Uint32:
        values.emplace_back(getArray<std::uint32_t, 6>(r));
        break;
    }
  }
  return values;
}

}  // namespace rfgrasp::drivers::ur::rtde
