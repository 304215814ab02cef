#pragma once
// The Robotiq 2F-85 behind hw::Gripper, over Modbus RTU (its RS-485 port, or a UR arm's tool
// communication bridged to a local pseudo-terminal) or Modbus TCP (a gateway).
//
// Thread safety: every Modbus transaction holds the link's lock, so state() may be called from
// another thread while open() or close() waits on a motion (it is served between that motion's
// polls). Motions themselves run one at a time; a second open()/close() waits for the first.

#include <memory>
#include <mutex>
#include <string>
#include <variant>

#include "core/common/error.hpp"
#include "core/hw/interfaces.hpp"
#include "drivers/robotiq/registers.hpp"

namespace rfgrasp::drivers::robotiq {

/// Modbus RTU on a serial line (an RS-485 adapter); the gripper's factory settings are the
/// defaults.
struct RtuTransport {
  std::string device;  ///< e.g. /dev/ttyUSB0
  int baud = 115200;
  char parity = 'N';  ///< 'N' none, 'E' even, 'O' odd
  int data_bits = 8;
  int stop_bits = 1;
};

/// Modbus TCP to a gateway that forwards to the gripper.
struct TcpTransport {
  std::string host = "127.0.0.1";  ///< name or address
  int port = 502;
};

/// How to reach the gripper and how long to wait for it; validate() says what is wrong.
struct Robotiq2F85Options {
  std::variant<RtuTransport, TcpTransport> transport = RtuTransport{"/dev/ttyUSB0"};
  int unit_id = kDefaultUnitId;  ///< Modbus slave id, 1..247
  /// How long one Modbus reply may take (libmodbus's response timeout; also its byte timeout).
  double response_timeout_s = 0.5;
  /// From the activation request until gSTA reads 3 (a real activation takes a few seconds).
  double activation_timeout_s = 15.0;
  /// From a motion request until gOBJ reports that the fingers stopped.
  double motion_timeout_s = 5.0;
  /// Time between status reads while waiting for activation or motion.
  double poll_period_s = 0.01;
};

/// The options' problems, if any: kInvalidArgument naming the field and what it accepts.
Expected<void> validate(const Robotiq2F85Options& options);

/// The gripper, activated and ready; create it with connect().
class Robotiq2F85 final : public hw::Gripper {
 public:
  /// Opens the link and activates the gripper: reset (rACT 0), then activate (rACT 1) and wait
  /// for gSTA 3 within activation_timeout_s. A gripper that already reports a completed
  /// activation without a fault is left as it is (its fingers do not move). Errors:
  /// kInvalidArgument for bad options, kUnavailable when the link cannot be opened or the
  /// gripper does not answer, kFailedPrecondition when the activation does not complete.
  static Expected<std::unique_ptr<Robotiq2F85>> connect(const Robotiq2F85Options& options);
  ~Robotiq2F85() override;
  Robotiq2F85(const Robotiq2F85&) = delete;
  Robotiq2F85& operator=(const Robotiq2F85&) = delete;

  /// Opens fully (rPR 0) at the given speed, within [0.02, 0.15] m/s; waits for the fingers to
  /// stop. object_detected is true when they stopped on something while opening (gOBJ 1).
  Expected<hw::GripperState> open(double speed_m_s) override;
  /// Closes (rPR 255) with a force within [20, 235] N at a speed within [0.02, 0.15] m/s; waits
  /// for the fingers to stop. object_detected is true when they stalled on something (gOBJ 2).
  /// A fault the gripper raises during the motion is returned in the state (hw::FaultKind
  /// kDevice); one present before it refuses the motion with kFailedPrecondition.
  Expected<hw::GripperState> close(double force_n, double speed_m_s) override;
  /// One status read. When the gripper does not answer, the last state read, with a
  /// hw::FaultKind::kCommunication fault naming what failed.
  Expected<hw::GripperState> state() override;
  [[nodiscard]] double maxWidth_m() const override { return kStroke_m; }

  /// The last status the gripper reported, raw (for diagnostics).
  [[nodiscard]] Status lastStatus() const;

 private:
  class Link;
  Robotiq2F85(std::unique_ptr<Link> link, Robotiq2F85Options options);
  Expected<void> activate();
  Expected<hw::GripperState> move(const Request& request, bool closing);
  // One status read under the link's lock, remembering what it read.
  Expected<Status> readStatus(const char* operation);
  Expected<void> writeRequest(const Request& request, const char* operation);
  // Polls the status until `done` holds or a fault shows, within timeout_s.
  template <typename Done>
  Expected<Status> pollUntil(Done done, double timeout_s, const char* operation);

  std::unique_ptr<Link> link_;
  Robotiq2F85Options options_;
  std::mutex motion_mutex_;  // one motion at a time; never held by state()
  mutable std::mutex status_mutex_;
  Status last_status_;
};

}  // namespace rfgrasp::drivers::robotiq
