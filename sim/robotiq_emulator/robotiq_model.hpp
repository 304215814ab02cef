#pragma once
// The registers of an emulated Robotiq 2F-85 and the controller behaviour behind them, written
// from the gripper's manual (not from any driver): 16 request bytes from 0x03E8, 16 status
// bytes from 0x07D0, activation, motions and the fault codes the real controller raises.
//
// Motions run on a worker thread against an hw::Gripper (the simulated cell's, or a fake). That
// gripper only opens fully or closes until contact, so a position request of 0 opens and any
// other closes: a request for an intermediate position closes until contact or fully.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

#include "core/hw/interfaces.hpp"
#include "sim/robotiq_emulator/modbus_codec.hpp"

namespace rfgrasp::sim {

/// Timing of the emulated controller.
struct RobotiqModelOptions {
  /// From rACT rising until gSTA reads 3 (a real gripper takes a few seconds; tests want it
  /// short).
  double activation_time_s = 0.02;
  /// The least time gOBJ reads 0 (moving) after a motion request, so that a driver sees the
  /// motion start even when the backend finishes at once.
  double motion_time_s = 0.02;
};

/// The emulated gripper's register banks and controller; thread-safe (the transports' threads
/// and the worker share it under one lock).
class RobotiqRegisterModel final : public modbus::RegisterBank {
 public:
  static constexpr std::uint16_t kRequestBase = 0x03E8;
  static constexpr std::uint16_t kStatusBase = 0x07D0;
  static constexpr int kBankRegisters = 8;  ///< 16 bytes each side; bytes 6..15 reserved

  /// `backend` must outlive the model. Once the constructor has read its initial width, the
  /// model calls it from its worker thread only, one call at a time (see withBackend).
  RobotiqRegisterModel(hw::Gripper& backend, RobotiqModelOptions options);
  ~RobotiqRegisterModel() override;
  RobotiqRegisterModel(const RobotiqRegisterModel&) = delete;
  RobotiqRegisterModel& operator=(const RobotiqRegisterModel&) = delete;

  /// Reads from either bank (the request bank reads back what was written) with function 0x03
  /// or 0x04; anything outside them is exception 0x02.
  std::uint8_t read(std::uint16_t address, std::span<std::uint16_t> out, bool input) override;
  /// Writes to the request bank only (exception 0x02 elsewhere), then acts on the new request.
  std::uint8_t write(std::uint16_t address, std::span<const std::uint16_t> values) override;

  /// Raises a gFLT code now (0 clears it). Like the real one's major faults it stays until a
  /// reset (rACT 0) and blocks motions while it lasts.
  void setDeviceFault(std::uint8_t gflt);
  /// The next motion request stops at once with this gFLT code instead of moving (e.g. 0x0E,
  /// overcurrent), the fingers where they were.
  void faultNextMotion(std::uint8_t gflt);
  /// Runs `change` on the backend while no motion uses it: for tests that script a fake
  /// gripper (its object width, its faults) while the emulator serves.
  void withBackend(const std::function<void(hw::Gripper&)>& change);
  /// How many motions the backend has run.
  [[nodiscard]] int motionCount() const;

 private:
  using Clock = std::chrono::steady_clock;
  struct Job {
    bool closing = false;
    double force_n = 0.0, speed_m_s = 0.0;
    std::uint64_t id = 0;
  };
  // Everything below runs under mutex_.
  void advance(Clock::time_point now);
  void act();
  void startMotion();
  [[nodiscard]] std::uint8_t requestByte(int index) const;
  [[nodiscard]] std::uint16_t statusRegister(int index) const;
  void workerLoop();
  void finish(const Job& job, const Expected<hw::GripperState>& result);

  hw::Gripper& backend_;
  RobotiqModelOptions options_;
  double stroke_m_ = 0.085;

  std::mutex backend_mutex_;  // held by the worker around each backend call
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::uint16_t request_[kBankRegisters] = {};
  bool prev_act_ = false;
  bool g_act_ = false, g_gto_ = false;
  std::uint8_t g_sta_ = 0, g_obj_ = 0, g_flt_ = 0, g_pr_ = 0, g_po_ = 0, g_cu_ = 0;
  std::optional<Clock::time_point> activation_done_at_;
  std::optional<std::uint8_t> next_motion_fault_;
  std::optional<Job> job_;
  std::uint64_t generation_ = 0;  // the latest motion request; older results are stale
  int motions_ = 0;
  bool stop_ = false;
  std::thread worker_;
};

}  // namespace rfgrasp::sim
