#pragma once
// hw::RfReader for an LLRP 1.0.1 reader with the Impinj extensions (Speedway R420, R700): the
// driver sets the reader up on connect and runs one ROSpec per readCycle, reporting phase and
// peak RSSI. No receive thread: readCycle reads the socket itself with poll deadlines.
//
// Thread safety: antennas() and the status accessors may be called from any thread at any time;
// readCycle calls are serialised (a second caller waits for the first).

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/common/clock.hpp"
#include "core/common/error.hpp"
#include "core/hw/interfaces.hpp"
#include "drivers/llrp/llrp_codec.hpp"
#include "drivers/llrp/llrp_connection.hpp"

namespace rfgrasp::drivers::llrp {

/// Channel frequencies used when the reader reports no hop or fixed frequency table:
/// ChannelIndex i (1-based) is first_hz + (i - 1) * spacing_hz, for i in 1..count.
struct ChannelPlan {
  double first_hz = 0.0;
  double spacing_hz = 0.0;
  int count = 0;
};

/// How to reach and set up the reader.
struct LlrpReaderOptions {
  std::string host;
  int port = kDefaultPort;
  double connect_timeout_s = 3.0;   ///< TCP connect
  double response_timeout_s = 5.0;  ///< each request's response, and the ConnectionAttemptEvent
  /// The antennas read, by port, with their poses from the cell config (the reader knows ports
  /// only). Every port must exist on the reader.
  std::vector<hw::AntennaInfo> antennas;
  double transmit_power_dbm = 30.0;  ///< mapped to the nearest entry of the reader's power table
  double keepalive_period_s = 1.0;   ///< 0 disables keepalives (and the dead-link check)
  double reconnect_initial_s = 0.5;  ///< wait after the first failed reconnect; doubles
  double reconnect_max_s = 30.0;     ///< upper bound of that wait
  std::optional<ChannelPlan> channel_plan;  ///< fallback when the reader reports no channels
  std::uint16_t report_every_n_tags = 1;    ///< ROReportSpec N: 1 streams every read at once
  std::uint32_t rospec_id = 1;
  Clock clock = steadyClock();  ///< the driver's monotonic clock, for stamps and deadlines
};

/// The LLRP reader driver.
class LlrpReader final : public hw::RfReader {
 public:
  /// Validates the options, connects and runs the setup sequence (see README.md). Fails with
  /// kInvalidArgument for bad options or antenna ports the reader lacks, kUnavailable when the
  /// reader cannot be reached or another client holds it, kFailedPrecondition when it refuses a
  /// request (naming the message, status code and description).
  static Expected<std::unique_ptr<LlrpReader>> connect(const LlrpReaderOptions& options);
  /// Sends CLOSE_CONNECTION (best effort) and closes the socket.
  ~LlrpReader() override;
  LlrpReader(const LlrpReader&) = delete;
  LlrpReader& operator=(const LlrpReader&) = delete;

  /// The configured antennas (immutable; safe from any thread).
  [[nodiscard]] std::vector<hw::AntennaInfo> antennas() const override;
  /// START_ROSPEC, collects RO_ACCESS_REPORTs for `duration_s`, STOP_ROSPEC, returns the reads.
  /// A lost connection (socket error, ConnectionCloseEvent or 3 missed keepalives) gives
  /// kUnavailable naming the reader; the next call reconnects (re-running the setup) with
  /// back-off. Any failed cycle drops the connection so that the next one starts clean.
  Expected<std::vector<hw::TagRead>> readCycle(double duration_s) override;

  /// Antenna ports the reader reported disconnected (AntennaEvent) and not reconnected since.
  [[nodiscard]] std::vector<int> disconnectedAntennas() const;
  /// Reports not turned into reads since connect, by reason.
  [[nodiscard]] DropCounts dropCounts() const;
  /// Whether a connection is up and set up.
  [[nodiscard]] bool connected() const;
  /// The channel frequencies in use (from the reader's capabilities or the channel plan).
  [[nodiscard]] std::vector<double> channelFrequencies_hz() const;
  /// The transmit power table index chosen for options().transmit_power_dbm.
  [[nodiscard]] std::uint16_t powerIndex() const;

 private:
  explicit LlrpReader(LlrpReaderOptions options);
  // Connects and runs the whole setup sequence; on failure the connection is closed.
  Expected<void> setup();
  Expected<void> configure(const ReaderCapabilities& caps);
  // Sends `request` (of `type`) and waits for its response, handling what else arrives.
  Expected<Message> transact(std::uint16_t type, const Bytes& request);
  // Receives until `done(message)` or the deadline (then std::nullopt). Keepalives, events,
  // reports and ERROR_MESSAGE are handled here and never reach `done`.
  Expected<std::optional<Message>> pump(double deadline_s,
                                        const std::function<bool(const Message&)>& done);
  Expected<void> handleEvent(const Message& message);
  Expected<void> handleReport(const Message& message);
  void dropConnection(const Error& why);
  [[nodiscard]] std::string name() const;
  std::uint32_t nextId() { return next_id_++; }

  const LlrpReaderOptions options_;
  std::mutex cycle_mutex_;  ///< serialises readCycle; guards the members below it
  LlrpConnection connection_;
  std::uint32_t next_id_ = 1;
  bool collecting_ = false;  ///< reports belong to the running cycle
  std::vector<hw::TagRead> cycle_reads_;
  std::optional<StampReference> stamp_reference_;
  double last_rx_s_ = 0.0;
  double retry_at_s_ = 0.0;
  double backoff_s_ = 0.0;
  std::string last_failure_;

  mutable std::mutex state_mutex_;  ///< guards what other threads may read
  bool connected_ = false;
  std::set<int> disconnected_;
  DropCounts drops_;
  std::vector<double> channel_hz_;
  std::uint16_t power_index_ = 0;
};

}  // namespace rfgrasp::drivers::llrp
