#include "drivers/ur/rtde_client.hpp"

#include <fmt/format.h>

#include <chrono>

namespace rfgrasp::drivers::ur {

namespace {

using Clock = std::chrono::steady_clock;

Clock::time_point after(double seconds) {
  return Clock::now() +
         std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

double secondsLeft(Clock::time_point deadline) {
  return std::max(0.0, std::chrono::duration<double>(deadline - Clock::now()).count());
}

const char* typeName(rtde::Type t) {
  switch (t) {
    case rtde::Type::kRequestProtocolVersion:
      return "protocol version request";
    case rtde::Type::kGetUrControlVersion:
      return "controller version request";
    case rtde::Type::kSetupOutputs:
      return "output setup";
    case rtde::Type::kSetupInputs:
      return "input setup";
    case rtde::Type::kStart:
      return "start";
    case rtde::Type::kPause:
      return "pause";
    default:
      return "request";
  }
}

}  // namespace

Expected<std::unique_ptr<RtdeClient>> RtdeClient::connect(const std::string& host, int port,
                                                          double timeout_s, TextSink sink) {
  auto stream = TcpStream::connect(host, port, timeout_s);
  if (!stream) return std::unexpected(stream.error().withContext("RTDE"));
  return std::unique_ptr<RtdeClient>(new RtdeClient(std::move(*stream), std::move(sink)));
}

Expected<void> RtdeClient::write(rtde::Type type, std::span<const std::uint8_t> payload,
                                 double timeout_s) {
  const auto bytes = rtde::frame(type, payload);
  std::lock_guard lock(write_mutex_);
  return stream_.writeAll(bytes, timeout_s);
}

Expected<rtde::Packet> RtdeClient::nextPacket(double timeout_s) {
  const auto deadline = after(timeout_s);
  std::array<std::uint8_t, 4096> chunk{};
  while (true) {
    auto p = framer_.next();
    if (!p) return std::unexpected(p.error().withContext(fmt::format("RTDE from {}", peer())));
    if (*p) {
      if ((*p)->type == static_cast<std::uint8_t>(rtde::Type::kTextMessage)) {
        auto text = rtde::decodeTextMessage((*p)->payload);
        if (!text) return std::unexpected(text.error());
        if (sink_) sink_(*text);
        continue;
      }
      return std::move(**p);
    }
    auto n = stream_.readSome(chunk, secondsLeft(deadline));
    if (!n) return std::unexpected(n.error().withContext("RTDE"));
    framer_.append(std::span(chunk.data(), *n));
  }
}

Expected<rtde::Packet> RtdeClient::request(rtde::Type type, std::span<const std::uint8_t> payload,
                                           double timeout_s) {
  const auto deadline = after(timeout_s);
  if (auto ok = write(type, payload, timeout_s); !ok) return std::unexpected(ok.error());
  while (true) {
    auto p = nextPacket(secondsLeft(deadline));
    if (!p) {
      return std::unexpected(p.error().withContext(fmt::format("RTDE {}", typeName(type))));
    }
    // Data packages of a recipe already started may precede the reply (a pause).
    if (p->type == static_cast<std::uint8_t>(rtde::Type::kDataPackage)) continue;
    if (p->type != static_cast<std::uint8_t>(type)) {
      return fail(ErrorCode::kParse, fmt::format("RTDE {}: the controller answered with a packet "
                                                 "of type {}",
                                                 typeName(type), static_cast<int>(p->type)));
    }
    return p;
  }
}

Expected<void> RtdeClient::negotiate(double timeout_s) {
  const auto payload = rtde::protocolVersionRequest(rtde::kProtocolVersion);
  auto reply = request(rtde::Type::kRequestProtocolVersion, payload, timeout_s);
  if (!reply) return std::unexpected(reply.error());
  auto accepted = rtde::decodeAccepted(reply->payload, "the protocol version request");
  if (!accepted) return std::unexpected(accepted.error());
  if (!*accepted) {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("the controller at {} refused RTDE protocol version {} (it needs "
                            "software 3.2 or later on CB3, any e-Series)",
                            peer(), rtde::kProtocolVersion));
  }
  return {};
}

Expected<rtde::ControllerVersion> RtdeClient::controllerVersion(double timeout_s) {
  auto reply = request(rtde::Type::kGetUrControlVersion, {}, timeout_s);
  if (!reply) return std::unexpected(reply.error());
  return rtde::decodeControllerVersion(reply->payload);
}

Expected<rtde::Recipe> RtdeClient::setupOutputs(double frequency_hz,
                                                const std::vector<std::string>& names,
                                                double timeout_s) {
  const auto payload = rtde::setupOutputsRequest(frequency_hz, names);
  auto reply = request(rtde::Type::kSetupOutputs, payload, timeout_s);
  if (!reply) return std::unexpected(reply.error());
  auto recipe = rtde::decodeSetupReply(reply->payload, names, "outputs");
  if (recipe) outputs_ = *recipe;
  return recipe;
}

Expected<rtde::Recipe> RtdeClient::setupInputs(const std::vector<std::string>& names,
                                               double timeout_s) {
  const auto payload = rtde::setupInputsRequest(names);
  auto reply = request(rtde::Type::kSetupInputs, payload, timeout_s);
  if (!reply) return std::unexpected(reply.error());
  auto recipe = rtde::decodeSetupReply(reply->payload, names, "inputs");
  if (recipe) inputs_ = *recipe;
  return recipe;
}

Expected<void> RtdeClient::start(double timeout_s) {
  auto reply = request(rtde::Type::kStart, {}, timeout_s);
  if (!reply) return std::unexpected(reply.error());
  auto ok = rtde::decodeAccepted(reply->payload, "start");
  if (!ok) return std::unexpected(ok.error());
  if (!*ok) return fail(ErrorCode::kFailedPrecondition, "the controller refused to start RTDE");
  return {};
}

Expected<void> RtdeClient::pause(double timeout_s) {
  auto reply = request(rtde::Type::kPause, {}, timeout_s);
  if (!reply) return std::unexpected(reply.error());
  auto ok = rtde::decodeAccepted(reply->payload, "pause");
  if (!ok) return std::unexpected(ok.error());
  if (!*ok) return fail(ErrorCode::kFailedPrecondition, "the controller refused to pause RTDE");
  return {};
}

Expected<std::vector<rtde::Value>> RtdeClient::receiveData(double timeout_s) {
  const auto deadline = after(timeout_s);
  while (true) {
    auto p = nextPacket(secondsLeft(deadline));
    if (!p) return std::unexpected(p.error());
    if (p->type != static_cast<std::uint8_t>(rtde::Type::kDataPackage)) {
      // A late reply to a setup is harmless; anything else unasked is a protocol error.
      return fail(ErrorCode::kParse,
                  fmt::format("RTDE from {}: a packet of type {} while streaming", peer(),
                              static_cast<int>(p->type)));
    }
    return rtde::decodeDataPackage(p->payload, outputs_);
  }
}

Expected<void> RtdeClient::send(std::span<const rtde::Value> inputs, double timeout_s) {
  auto payload = rtde::dataPackage(inputs_, inputs);
  if (!payload) return std::unexpected(payload.error());
  return write(rtde::Type::kDataPackage, *payload, timeout_s);
}

void RtdeClient::shutdown() { stream_.shutdown(); }

}  // namespace rfgrasp::drivers::ur
