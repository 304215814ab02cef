#include "sim/robotiq_emulator/robotiq_model.hpp"

#include <algorithm>
#include <cmath>

namespace rfgrasp::sim {

namespace {

// gFLT codes the controller raises on its own (the manual's fault table).
constexpr std::uint8_t kActionDelayed = 0x05;
constexpr std::uint8_t kActivationBitNotSet = 0x07;
constexpr std::uint8_t kInternalFault = 0x0C;

// The manual's major faults (and over-temperature): the fingers do not move while one lasts.
bool blocking(std::uint8_t gflt) { return gflt == 0x08 || gflt >= 0x0A; }

// The 2F-85's ranges over the request bytes 0..255, linear in between.
double forceFor(std::uint8_t rfr) { return std::min(235.0, 20.0 + 215.0 * rfr / 255.0); }
double speedFor(std::uint8_t rsp) { return std::min(0.15, 0.02 + 0.13 * rsp / 255.0); }

std::chrono::steady_clock::duration span(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s));
}

}  // namespace

RobotiqRegisterModel::RobotiqRegisterModel(hw::Gripper& backend, RobotiqModelOptions options)
    : backend_(backend), options_(options) {
  stroke_m_ = backend_.maxWidth_m() > 0.0 ? backend_.maxWidth_m() : 0.085;
  if (auto st = backend_.state()) {
    const double open = std::clamp(st->width_m / stroke_m_, 0.0, 1.0);
    g_po_ = static_cast<std::uint8_t>(std::lround((1.0 - open) * 255.0));
  }
  worker_ = std::thread([this] { workerLoop(); });
}

RobotiqRegisterModel::~RobotiqRegisterModel() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  worker_.join();
}

std::uint8_t RobotiqRegisterModel::requestByte(int index) const {
  const std::uint16_t reg = request_[index / 2];
  return static_cast<std::uint8_t>(index % 2 == 0 ? reg >> 8 : reg & 0xFF);
}

std::uint16_t RobotiqRegisterModel::statusRegister(int index) const {
  const auto pack = [](int high, int low) { return static_cast<std::uint16_t>(high << 8 | low); };
  switch (index) {
    case 0:
      return pack((g_act_ ? 0x01 : 0) | (g_gto_ ? 0x08 : 0) | (g_sta_ << 4) | (g_obj_ << 6), 0);
    case 1:
      return pack(g_flt_, g_pr_);  // kFLT (high nibble) is always 0 here
    case 2:
      return pack(g_po_, g_cu_);
    default:
      return 0;
  }
}

std::uint8_t RobotiqRegisterModel::read(std::uint16_t address, std::span<std::uint16_t> out,
                                        bool /*input*/) {
  std::lock_guard lock(mutex_);
  advance(Clock::now());
  const auto within = [&](std::uint16_t base) {
    return address >= base && address + out.size() <= base + std::size_t{kBankRegisters};
  };
  if (within(kStatusBase)) {
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i] = statusRegister(static_cast<int>(address - kStatusBase + i));
    }
    return 0;
  }
  if (within(kRequestBase)) {
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = request_[address - kRequestBase + i];
    return 0;
  }
  return modbus::kIllegalDataAddress;
}

std::uint8_t RobotiqRegisterModel::write(std::uint16_t address,
                                         std::span<const std::uint16_t> values) {
  if (address < kRequestBase ||
      address + values.size() > kRequestBase + std::size_t{kBankRegisters}) {
    return modbus::kIllegalDataAddress;
  }
  std::lock_guard lock(mutex_);
  std::copy(values.begin(), values.end(), request_ + (address - kRequestBase));
  advance(Clock::now());
  act();
  return 0;
}

void RobotiqRegisterModel::setDeviceFault(std::uint8_t gflt) {
  std::lock_guard lock(mutex_);
  g_flt_ = gflt & 0x0F;
}

void RobotiqRegisterModel::faultNextMotion(std::uint8_t gflt) {
  std::lock_guard lock(mutex_);
  next_motion_fault_ = gflt & 0x0F;
}

void RobotiqRegisterModel::withBackend(const std::function<void(hw::Gripper&)>& change) {
  std::lock_guard lock(backend_mutex_);
  change(backend_);
}

int RobotiqRegisterModel::motionCount() const {
  std::lock_guard lock(mutex_);
  return motions_;
}

void RobotiqRegisterModel::advance(Clock::time_point now) {
  if (!activation_done_at_ || now < *activation_done_at_) return;
  activation_done_at_.reset();
  g_sta_ = 3;
  // A motion asked for during the activation ("action delayed") starts now.
  if (g_flt_ == kActionDelayed) g_flt_ = 0;
  if (requestByte(0) & 0x08) startMotion();
}

// Acts on the request bank after a write.
void RobotiqRegisterModel::act() {
  const std::uint8_t action = requestByte(0);
  const bool r_act = (action & 0x01) != 0, r_gto = (action & 0x08) != 0;
  if (!r_act) {
    // Reset: clears the activation and every fault; a go-to without activation is refused.
    prev_act_ = false;
    g_act_ = g_gto_ = false;
    g_sta_ = g_obj_ = g_cu_ = 0;
    g_flt_ = r_gto ? kActivationBitNotSet : 0;
    activation_done_at_.reset();
    job_.reset();
    ++generation_;  // a motion in progress no longer reports
    return;
  }
  if (!prev_act_) {
    prev_act_ = true;
    g_act_ = true;
    g_sta_ = 1;
    g_flt_ = 0;
    activation_done_at_ = Clock::now() + span(options_.activation_time_s);
    advance(Clock::now());
  }
  if (g_sta_ != 3) {
    if (r_gto) g_flt_ = kActionDelayed;
    return;
  }
  if (!r_gto) {
    g_gto_ = false;
    return;
  }
  // A motion starts when rGTO rises or the position request changes.
  if (!g_gto_ || requestByte(3) != g_pr_) startMotion();
}

void RobotiqRegisterModel::startMotion() {
  g_gto_ = true;
  g_pr_ = requestByte(3);
  g_obj_ = 0;
  if (blocking(g_flt_)) return;  // the fingers stay put until a reset
  if (g_flt_ != 0) g_flt_ = 0;   // a priority or minor fault clears with a valid request
  ++generation_;
  if (next_motion_fault_) {
    g_flt_ = *next_motion_fault_;
    g_cu_ = 0;
    next_motion_fault_.reset();
    return;
  }
  g_cu_ = 10;  // about 0.1 A while the fingers travel
  job_ = Job{g_pr_ != 0, forceFor(requestByte(5)), speedFor(requestByte(4)), generation_};
  wake_.notify_all();
}

void RobotiqRegisterModel::workerLoop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || job_.has_value(); });
    if (stop_) return;
    const Job job = *job_;
    job_.reset();
    const auto started = Clock::now();
    lock.unlock();
    Expected<hw::GripperState> result;
    {
      std::lock_guard backend_lock(backend_mutex_);
      result =
          job.closing ? backend_.close(job.force_n, job.speed_m_s) : backend_.open(job.speed_m_s);
    }
    lock.lock();
    ++motions_;
    // Hold gOBJ at 0 for the motion's least duration; a stop ends the wait early.
    wake_.wait_until(lock, started + span(options_.motion_time_s), [&] { return stop_; });
    if (stop_) return;
    finish(job, result);
  }
}

void RobotiqRegisterModel::finish(const Job& job, const Expected<hw::GripperState>& result) {
  if (!result || result->fault.active()) {
    // The backend refused or faulted (e.g. the simulated cell's injected gripper fault).
    if (job.id == generation_) g_flt_ = kInternalFault;
    g_cu_ = 0;
    return;
  }
  const double open = std::clamp(result->width_m / stroke_m_, 0.0, 1.0);
  g_po_ = static_cast<std::uint8_t>(std::lround((1.0 - open) * 255.0));
  if (job.id != generation_) return;  // superseded or reset: the newer request reports
  if (!result->object_detected) {
    g_obj_ = 3;
    g_cu_ = 0;
    return;
  }
  g_obj_ = job.closing ? 2 : 1;
  // Holding current grows with the force limit: about 0.1 A at 20 N up to 0.7 A at 235 N.
  g_cu_ = static_cast<std::uint8_t>(10 + std::lround(60.0 * (job.force_n - 20.0) / 215.0));
}

}  // namespace rfgrasp::sim
