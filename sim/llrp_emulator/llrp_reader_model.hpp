#pragma once
// The emulated reader's protocol state, apart from sockets and threads: it answers one client
// message at a time, runs the active ROSpec on the backing reader in slices and tells what to
// send. Not thread-safe; the emulator calls it under its lock.

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include "core/hw/interfaces.hpp"
#include "sim/llrp_emulator/llrp_emulator.hpp"
#include "sim/llrp_emulator/llrp_specs.hpp"
#include "sim/llrp_emulator/llrp_wire.hpp"

namespace rfgrasp::sim::llrp {

/// A message to send, and whether it is an RO_ACCESS_REPORT (which setReportDelay holds).
struct Outgoing {
  Bytes bytes;
  bool is_report = false;
};

/// The emulated reader's state: configuration, ROSpecs and the running inventory.
class ReaderModel {
 public:
  /// Times are seconds on a steady clock, as the caller reads it.
  ReaderModel(hw::RfReader& reader, const LlrpEmulatorOptions& options);

  /// A client connected: the connection event; keepalives start.
  void onConnect(double now_s, std::vector<Outgoing>& out);
  /// The client went away: keepalives stop (a running ROSpec goes on, its reports are lost).
  void onDisconnect();
  /// Answers one whole message whose version is supported. Returns false when the
  /// connection is to be closed once `out` is sent (CLOSE_CONNECTION).
  bool handle(const Header& h, std::span<const std::uint8_t> body, double now_s,
              std::vector<Outgoing>& out);
  /// Does what is due by `now_s`: inventory slices, stop triggers, keepalives.
  void tick(double now_s, std::vector<Outgoing>& out);
  /// When tick() has something to do next, or infinity.
  [[nodiscard]] double nextDue_s() const;

  /// A message id for a message the reader starts.
  std::uint32_t nextId() { return next_id_++; }
  /// See LlrpEmulator::setAntennaConnected.
  Expected<void> setAntennaConnected(int port, bool connected, std::vector<Outgoing>& out);
  /// Whether the client left events of this type (EventNotificationState numbering) on.
  [[nodiscard]] bool eventEnabled(std::uint16_t event_type) const;
  [[nodiscard]] std::vector<LlrpRoSpecStatus> roSpecs() const;

 private:
  struct Config {
    ReportSpec report;
    std::uint32_t keepalive_ms = 0;
    std::map<std::uint16_t, bool> events;
  };
  static Config factoryConfig();

  Bytes respond(const Header& h, std::span<const std::uint8_t> body, double now_s,
                std::vector<Outgoing>& out, bool& keep_open);
  Status setReaderConfig(std::span<const std::uint8_t> body);
  Status addRoSpec(std::span<const std::uint8_t> body);
  Status roSpecCommand(std::uint16_t type, std::uint32_t id, double now_s,
                       std::vector<Outgoing>& out);
  void startRoSpec(RoSpec& spec, double now_s, std::vector<Outgoing>& out);
  void endRoSpec(std::vector<Outgoing>& out);
  void runSlice(std::vector<Outgoing>& out);
  void flushReports(std::vector<Outgoing>& out, bool even_if_empty = false);
  [[nodiscard]] const ReportSpec& activeReportSpec() const;
  [[nodiscard]] ParseContext context() const { return {ports_, impinj_extensions_}; }

  hw::RfReader& reader_;
  LlrpEmulatorOptions options_;
  std::vector<int> ports_;
  std::vector<bool> antenna_connected_;
  Config config_ = factoryConfig();
  bool impinj_extensions_ = false;
  std::map<std::uint32_t, RoSpec> rospecs_;
  std::uint32_t next_id_ = 1;

  // The running ROSpec (at most one).
  std::optional<std::uint32_t> active_;
  double next_slice_s_ = 0.0;
  double stop_at_s_ = std::numeric_limits<double>::infinity();
  std::vector<PendingRead> pending_;
  bool reader_failing_ = false;

  bool connected_ = false;
  double next_keepalive_s_ = std::numeric_limits<double>::infinity();
};

}  // namespace rfgrasp::sim::llrp
