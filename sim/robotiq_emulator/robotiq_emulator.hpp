#pragma once
// A protocol emulator of the Robotiq 2F-85: the gripper's Modbus registers (robotiq_model.hpp)
// served over Modbus TCP on 127.0.0.1 and over Modbus RTU on a pseudo-terminal, so that the real
// driver (drivers/robotiq) can be tested without the gripper, and with the failures a real link
// has (fault injection below). Test equipment: it shares no code with the driver.
//
// Each transport has one thread that serves it; the destructor stops and joins them.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "core/common/error.hpp"
#include "core/hw/interfaces.hpp"
#include "sim/robotiq_emulator/robotiq_model.hpp"

namespace rfgrasp::sim {

/// Which transports to serve, and as which unit.
struct RobotiqEmulatorOptions {
  int unit_id = 9;   ///< the gripper's factory Modbus id
  bool tcp = true;   ///< serve Modbus TCP on 127.0.0.1
  int tcp_port = 0;  ///< 0: an ephemeral port (see tcpPort())
  bool rtu = true;   ///< serve Modbus RTU on a pseudo-terminal (see rtuDevice())
  RobotiqModelOptions model;
};

/// Ways to break the replies, for tests of a driver's error paths.
enum class ReplyCorruption {
  kNone,
  /// RTU: a wrong CRC. TCP, which has no checksum of its own: a garbled PDU whose byte count
  /// (reads) or register count (writes) disagrees with the request.
  kCorrupted,
  kTruncated,           ///< only the first half of each reply
  kWrongUnitId,         ///< replies from another unit id (CRC recomputed on RTU)
  kWrongTransactionId,  ///< TCP: the transaction id plus one. RTU: as kWrongUnitId
};

/// The emulated gripper on its transports; start() it, point a driver at tcpPort() or
/// rtuDevice().
class RobotiqEmulator {
 public:
  /// Starts the transports the options ask for. kUnavailable when a socket or pseudo-terminal
  /// cannot be set up, kInvalidArgument for a unit id outside 1..247 or a port outside 0..65535.
  static Expected<std::unique_ptr<RobotiqEmulator>> start(hw::Gripper& backend,
                                                          const RobotiqEmulatorOptions& options);
  ~RobotiqEmulator();
  RobotiqEmulator(const RobotiqEmulator&) = delete;
  RobotiqEmulator& operator=(const RobotiqEmulator&) = delete;

  /// The TCP port bound on 127.0.0.1 (0 when TCP is off).
  [[nodiscard]] int tcpPort() const;
  /// The pseudo-terminal's slave side, e.g. /dev/pts/3, for the driver to open (empty when RTU
  /// is off). The emulator holds it open too, so that the line stays up between the driver's
  /// opens.
  [[nodiscard]] const std::string& rtuDevice() const;

  /// The emulated gripper's registers (device faults: setDeviceFault, faultNextMotion).
  RobotiqRegisterModel& model();

  // Link fault injection; each holds until changed.
  /// Reads requests and answers none.
  void setSilent(bool silent);
  /// Waits this long before each reply.
  void setReplyDelay(double delay_s);
  void setCorruption(ReplyCorruption corruption);
  /// Closes every TCP connection now (the next ones are accepted as usual). RTU lines have no
  /// connection to drop; setSilent stands in for a cut cable there.
  void dropConnections();

  /// Requests received, answered or not, over both transports (frames that parsed).
  [[nodiscard]] std::uint64_t requestCount() const;

 private:
  struct Impl;
  explicit RobotiqEmulator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfgrasp::sim
