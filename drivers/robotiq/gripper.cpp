#include "drivers/robotiq/gripper.hpp"

#include <fmt/format.h>
#include <modbus.h>
#include <spdlog/spdlog.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <thread>

namespace rfgrasp::drivers::robotiq {

namespace {

using Steady = std::chrono::steady_clock;

Steady::duration seconds(double s) {
  return std::chrono::duration_cast<Steady::duration>(std::chrono::duration<double>(s));
}

bool positiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

Error invalid(std::string message) {
  return Error{ErrorCode::kInvalidArgument, "Robotiq gripper option " + std::move(message)};
}

// Which faults stop the gripper until it is reactivated (the manual's major faults, and the
// over-temperature fault). The priority faults 0x05 and 0x07 concern the order of requests,
// and 0x09 clears itself once the robot talks again: neither refuses a motion.
bool blocksMotion(std::uint8_t gflt) {
  return gflt == fault::kOverTemperature || gflt >= fault::kUnderVoltage;
}

enum class Motion { kNone, kOpening, kClosing };

hw::GripperState toState(const Status& s, Motion motion) {
  hw::GripperState st;
  st.width_m = countToWidth_m(s.position);
  const auto obj = s.objectStatus();
  switch (motion) {
    case Motion::kOpening:
      st.object_detected = obj == ObjectStatus::kContactOpening;
      break;
    case Motion::kClosing:
      st.object_detected = obj == ObjectStatus::kContactClosing;
      break;
    case Motion::kNone:
      st.object_detected =
          obj == ObjectStatus::kContactOpening || obj == ObjectStatus::kContactClosing;
      break;
  }
  if (const std::string f = describeFault(s); !f.empty()) {
    st.fault = {hw::FaultKind::kDevice, "Robotiq gripper reports " + f};
  }
  return st;
}

}  // namespace

Expected<void> validate(const Robotiq2F85Options& o) {
  if (const auto* rtu = std::get_if<RtuTransport>(&o.transport)) {
    if (rtu->device.empty()) {
      return std::unexpected(invalid("rtu.device is empty: name the serial port (/dev/ttyUSB0)"));
    }
    if (rtu->baud <= 0) {
      return std::unexpected(invalid(
          fmt::format("rtu.baud must be positive (the gripper uses 115200), got {}", rtu->baud)));
    }
    if (rtu->parity != 'N' && rtu->parity != 'E' && rtu->parity != 'O') {
      return std::unexpected(invalid(fmt::format(
          "rtu.parity '{}' is not one of 'N', 'E', 'O' (the gripper uses 'N')", rtu->parity)));
    }
    if (rtu->data_bits < 5 || rtu->data_bits > 8) {
      return std::unexpected(invalid(
          fmt::format("rtu.data_bits must be 5..8 (the gripper uses 8), got {}", rtu->data_bits)));
    }
    if (rtu->stop_bits != 1 && rtu->stop_bits != 2) {
      return std::unexpected(invalid(fmt::format(
          "rtu.stop_bits must be 1 or 2 (the gripper uses 1), got {}", rtu->stop_bits)));
    }
  } else {
    const auto& tcp = std::get<TcpTransport>(o.transport);
    if (tcp.host.empty()) {
      return std::unexpected(invalid("tcp.host is empty: name the Modbus TCP gateway"));
    }
    if (tcp.port < 1 || tcp.port > 65535) {
      return std::unexpected(
          invalid(fmt::format("tcp.port {} is outside 1..65535 (Modbus TCP uses 502)", tcp.port)));
    }
  }
  if (o.unit_id < 1 || o.unit_id > 247) {
    return std::unexpected(invalid(
        fmt::format("unit_id {} is outside 1..247 (the gripper's factory id is 9)", o.unit_id)));
  }
  const std::pair<const char*, double> durations[] = {
      {"response_timeout_s", o.response_timeout_s},
      {"activation_timeout_s", o.activation_timeout_s},
      {"motion_timeout_s", o.motion_timeout_s},
      {"poll_period_s", o.poll_period_s}};
  for (const auto& [name, value] : durations) {
    if (!positiveFinite(value)) {
      return std::unexpected(
          invalid(fmt::format("{} must be a positive number of seconds, got {}", name, value)));
    }
  }
  return {};
}

// One libmodbus context and the lock that serializes its transactions. After a failed
// transaction the link is suspect (a late reply may still arrive): the next transaction first
// reconnects (TCP, or a serial port that failed at the OS level, e.g. an adapter unplugged and
// plugged back) or flushes the line (RTU timeouts and garbled replies).
class Robotiq2F85::Link {
 public:
  Link(modbus_t* ctx, bool tcp, std::string where)
      : ctx_(ctx), tcp_(tcp), where_(std::move(where)) {}
  ~Link() {
    modbus_close(ctx_);
    modbus_free(ctx_);
  }
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;

  static Expected<std::unique_ptr<Link>> open(const Robotiq2F85Options& o) {
    modbus_t* ctx = nullptr;
    std::string where;
    bool tcp = false;
    if (const auto* rtu = std::get_if<RtuTransport>(&o.transport)) {
      where = rtu->device;
      ctx = modbus_new_rtu(rtu->device.c_str(), rtu->baud, rtu->parity, rtu->data_bits,
                           rtu->stop_bits);
    } else {
      const auto& t = std::get<TcpTransport>(o.transport);
      where = fmt::format("{}:{}", t.host, t.port);
      tcp = true;
      ctx = modbus_new_tcp_pi(t.host.c_str(), std::to_string(t.port).c_str());
    }
    if (ctx == nullptr) {
      return fail(ErrorCode::kInvalidArgument,
                  fmt::format("cannot set up Modbus for the Robotiq gripper on {}: {}", where,
                              modbus_strerror(errno)));
    }
    auto link = std::make_unique<Link>(ctx, tcp, where);
    modbus_set_slave(ctx, o.unit_id);
    const auto whole = static_cast<std::uint32_t>(std::min(o.response_timeout_s, 3600.0));
    const auto micros =
        static_cast<std::uint32_t>(std::lround((o.response_timeout_s - whole) * 1e6)) % 1000000u;
    modbus_set_response_timeout(ctx, whole, micros);
    modbus_set_byte_timeout(ctx, whole, micros);
    if (modbus_connect(ctx) != 0) {
      return fail(ErrorCode::kUnavailable,
                  fmt::format("connecting to the Robotiq gripper on {} failed: {}", where,
                              modbus_strerror(errno)));
    }
    return link;
  }

  Expected<void> read(std::uint16_t address, std::span<std::uint16_t> out, const char* operation) {
    std::lock_guard lock(mutex_);
    if (auto ok = recover(address, operation); !ok) return ok;
    const int n = static_cast<int>(out.size());
    if (modbus_read_input_registers(ctx_, address, n, out.data()) != n) {
      return failed(address, operation);
    }
    return {};
  }

  Expected<void> write(std::uint16_t address, std::span<const std::uint16_t> in,
                       const char* operation) {
    std::lock_guard lock(mutex_);
    if (auto ok = recover(address, operation); !ok) return ok;
    const int n = static_cast<int>(in.size());
    if (modbus_write_registers(ctx_, address, n, in.data()) != n) {
      return failed(address, operation);
    }
    return {};
  }

 private:
  Expected<void> recover(std::uint16_t address, const char* operation) {
    if (!suspect_) return {};
    // libmodbus's own error codes start at MODBUS_ENOBASE; below it errno is the OS's.
    const bool os_error = last_errno_ != ETIMEDOUT && last_errno_ < MODBUS_ENOBASE;
    if (tcp_ || os_error) {
      modbus_close(ctx_);
      if (modbus_connect(ctx_) != 0) return failed(address, operation);
    } else {
      modbus_flush(ctx_);
    }
    suspect_ = false;
    return {};
  }

  std::unexpected<Error> failed(std::uint16_t address, const char* operation) {
    const int err = errno;
    suspect_ = true;
    last_errno_ = err;
    return fail(ErrorCode::kUnavailable,
                fmt::format("{} (register 0x{:04X}) on {} failed: {}", operation, address, where_,
                            modbus_strerror(err)));
  }

  std::mutex mutex_;
  modbus_t* ctx_;
  bool tcp_;
  bool suspect_ = false;
  int last_errno_ = 0;
  std::string where_;
};

Robotiq2F85::Robotiq2F85(std::unique_ptr<Link> link, Robotiq2F85Options options)
    : link_(std::move(link)), options_(std::move(options)) {}

Robotiq2F85::~Robotiq2F85() = default;

Expected<std::unique_ptr<Robotiq2F85>> Robotiq2F85::connect(const Robotiq2F85Options& options) {
  if (auto ok = validate(options); !ok) return std::unexpected(ok.error());
  auto link = Link::open(options);
  if (!link) return std::unexpected(link.error());
  std::unique_ptr<Robotiq2F85> gripper(new Robotiq2F85(std::move(*link), options));
  if (auto ok = gripper->activate(); !ok) return std::unexpected(ok.error());
  return gripper;
}

Status Robotiq2F85::lastStatus() const {
  std::lock_guard lock(status_mutex_);
  return last_status_;
}

Expected<Status> Robotiq2F85::readStatus(const char* operation) {
  std::array<std::uint16_t, kRegisterCount> regs{};
  if (auto ok = link_->read(kStatusAddress, regs, operation); !ok) {
    return std::unexpected(ok.error());
  }
  auto status = decodeStatus(regs);
  if (status) {
    std::lock_guard lock(status_mutex_);
    last_status_ = *status;
  }
  return status;
}

Expected<void> Robotiq2F85::writeRequest(const Request& request, const char* operation) {
  const auto regs = encode(request);
  return link_->write(kRequestAddress, regs, operation);
}

template <typename Done>
Expected<Status> Robotiq2F85::pollUntil(Done done, double timeout_s, const char* operation) {
  const auto deadline = Steady::now() + seconds(timeout_s);
  for (;;) {
    auto s = readStatus("reading the gripper status");
    if (!s) return s;
    if (done(*s) || blocksMotion(s->fault)) return s;
    if (Steady::now() >= deadline) {
      const std::string f = describeFault(*s);
      return fail(ErrorCode::kUnavailable,
                  fmt::format("the Robotiq gripper did not finish {} within {} s (gSTA {}, gOBJ "
                              "{}, gPR {}, gPO {}{}{})",
                              operation, timeout_s, s->activation, s->object, s->position_echo,
                              s->position, f.empty() ? "" : ", ", f));
    }
    std::this_thread::sleep_for(seconds(options_.poll_period_s));
  }
}

Expected<void> Robotiq2F85::activate() {
  auto s = readStatus("reading the gripper status");
  if (!s) return std::unexpected(s.error());
  if (s->activated && s->activationComplete() && !blocksMotion(s->fault)) return {};
  // A reset first: it clears latched faults, and rACT must rise from 0 to start an activation.
  if (auto ok = writeRequest(Request{}, "writing the reset request (rACT 0)"); !ok) return ok;
  auto reset = pollUntil([](const Status& st) { return !st.activated; },
                         options_.activation_timeout_s, "its reset");
  if (!reset) return std::unexpected(reset.error());
  Request act;
  act.activate = true;
  if (auto ok = writeRequest(act, "writing the activation request (rACT 1)"); !ok) return ok;
  auto done = pollUntil([](const Status& st) { return st.activated && st.activationComplete(); },
                        options_.activation_timeout_s, "its activation");
  if (!done) return std::unexpected(done.error());
  if (!done->activationComplete()) {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("the Robotiq gripper's activation failed: {}; check that nothing "
                            "blocks the fingers, then reconnect",
                            describeFault(*done)));
  }
  spdlog::info("Robotiq 2F-85 activated");
  return {};
}

Expected<hw::GripperState> Robotiq2F85::open(double speed_m_s) {
  if (!(speed_m_s >= kMinSpeed_m_s && speed_m_s <= kMaxSpeed_m_s)) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("finger speed {} m/s is outside the gripper's range [{}, {}] m/s",
                            speed_m_s, kMinSpeed_m_s, kMaxSpeed_m_s));
  }
  Request r;
  r.activate = r.go_to = true;
  r.position = 0;
  r.speed = speedToCount(speed_m_s);
  r.force = forceToCount(kMinForce_n);  // the force limits a grip, not an opening
  return move(r, false);
}

Expected<hw::GripperState> Robotiq2F85::close(double force_n, double speed_m_s) {
  if (!(force_n >= kMinForce_n && force_n <= kMaxForce_n)) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("grip force {} N is outside the gripper's range [{}, {}] N", force_n,
                            kMinForce_n, kMaxForce_n));
  }
  if (!(speed_m_s >= kMinSpeed_m_s && speed_m_s <= kMaxSpeed_m_s)) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("finger speed {} m/s is outside the gripper's range [{}, {}] m/s",
                            speed_m_s, kMinSpeed_m_s, kMaxSpeed_m_s));
  }
  Request r;
  r.activate = r.go_to = true;
  r.position = 255;
  r.speed = speedToCount(speed_m_s);
  r.force = forceToCount(force_n);
  return move(r, true);
}

Expected<hw::GripperState> Robotiq2F85::move(const Request& target, bool closing) {
  std::lock_guard motion(motion_mutex_);
  const char* what = closing ? "closing" : "opening";
  auto before = readStatus("reading the gripper status");
  if (!before) return std::unexpected(before.error());
  if (blocksMotion(before->fault)) {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("gripper fault: {}; reconnect to reactivate the gripper",
                            describeFault(*before)));
  }
  if (!before->activated || !before->activationComplete()) {
    return fail(ErrorCode::kFailedPrecondition,
                fmt::format("the Robotiq gripper is not activated (gACT {}, gSTA {}); reconnect "
                            "to activate it",
                            before->activated ? 1 : 0, before->activation));
  }
  // The gripper moves when rPR changes or rGTO rises; asking again for the position it already
  // acts on needs rGTO to fall first, or the status would still be the previous motion's.
  if (before->go_to && before->position_echo == target.position) {
    Request stop = target;
    stop.go_to = false;
    if (auto ok = writeRequest(stop, "writing the stop request (rGTO 0)"); !ok) {
      return std::unexpected(ok.error());
    }
    auto stopped = pollUntil([](const Status& s) { return !s.go_to; }, options_.motion_timeout_s,
                             "taking the stop request");
    if (!stopped) return std::unexpected(stopped.error());
  }
  if (auto ok = writeRequest(target, closing ? "writing the close request (rPR 255)"
                                             : "writing the open request (rPR 0)");
      !ok) {
    return std::unexpected(ok.error());
  }
  auto done = pollUntil(
      [&](const Status& s) {
        return s.go_to && s.position_echo == target.position &&
               s.objectStatus() != ObjectStatus::kMoving;
      },
      options_.motion_timeout_s, what);
  if (!done) return std::unexpected(done.error());
  return toState(*done, closing ? Motion::kClosing : Motion::kOpening);
}

Expected<hw::GripperState> Robotiq2F85::state() {
  auto s = readStatus("reading the gripper status");
  if (!s) {
    hw::GripperState st = toState(lastStatus(), Motion::kNone);
    st.fault = {hw::FaultKind::kCommunication, s.error().message};
    return st;
  }
  return toState(*s, Motion::kNone);
}

}  // namespace rfgrasp::drivers::robotiq
