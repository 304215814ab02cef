#pragma once
// An LLRP 1.0.1 reader emulator over any hw::RfReader: it serves an Impinj-class reader's
// protocol on TCP (127.0.0.1) and runs the client's ROSpecs on the backing reader's read
// cycles, so that the real LLRP driver can be tested without a reader, and with the failures a
// real one has (fault injection below). Test equipment: it shares no code with the driver.
//
// One serve thread accepts one client at a time, answers its messages, paces the inventory in
// wall-clock slices and sends reports and keepalives; the destructor stops and joins it. The
// backing reader is only called from that thread, while the emulator lives.

#include <cstdint>
#include <memory>
#include <vector>

#include "core/common/error.hpp"
#include "core/hw/interfaces.hpp"

namespace rfgrasp::sim {

/// The reader's channel plan: channel i (0-based) is first + i * spacing. The capabilities'
/// frequency hop table lists these in order, so a report's ChannelIndex is i + 1.
struct LlrpChannelPlan {
  double first_channel_hz = 902.75e6;
  double channel_spacing_hz = 500e3;
  int channel_count = 50;
};

/// What the emulator serves and how it paces the inventory.
struct LlrpEmulatorOptions {
  int port = 5084;  ///< the LLRP port; 0: an ephemeral one (see port())
  LlrpChannelPlan channel_plan;
  /// Each read cycle asked of the backing reader covers this much time, and is asked for
  /// when that much wall-clock time has passed in a running ROSpec.
  double read_slice_s = 0.05;
  /// The reader's clock against the wall clock: each wall-clock slice asks the backing reader
  /// for read_slice_s * time_scale of reads (a simulated cell that runs faster than real time).
  double time_scale = 1.0;
  /// The transmit power table of the capabilities: min to max in steps, dBm.
  double min_transmit_power_dbm = 10.0;
  double max_transmit_power_dbm = 30.0;
  double transmit_power_step_db = 0.25;
};

/// The LLRP states of an ROSpec.
enum class LlrpRoSpecState { kDisabled = 0, kInactive = 1, kActive = 2 };

/// An ROSpec the client added, and where it stands.
struct LlrpRoSpecStatus {
  std::uint32_t id = 0;
  LlrpRoSpecState state = LlrpRoSpecState::kDisabled;
};

/// The emulated reader on its TCP port; start() it and point the driver at port().
class LlrpEmulator {
 public:
  /// Binds 127.0.0.1:options.port and starts serving. kInvalidArgument for a port outside
  /// 0..65535, an empty channel plan or a non-positive slice; kUnavailable when the socket
  /// cannot be set up (e.g. the port is taken).
  static Expected<std::unique_ptr<LlrpEmulator>> start(hw::RfReader& reader,
                                                       const LlrpEmulatorOptions& options);
  /// Tells a connected client (ConnectionCloseEvent), closes and joins the serve thread.
  ~LlrpEmulator();
  LlrpEmulator(const LlrpEmulator&) = delete;
  LlrpEmulator& operator=(const LlrpEmulator&) = delete;

  /// The bound TCP port.
  [[nodiscard]] int port() const;

  // Observations for tests.
  /// The type of every message received, in order, over all connections (custom messages
  /// appear as 1023). Messages whose header could not be framed are not listed.
  [[nodiscard]] std::vector<std::uint16_t> receivedMessageTypes() const;
  /// Whether a client is connected now.
  [[nodiscard]] bool connected() const;
  /// The ROSpecs added and not deleted, by id.
  [[nodiscard]] std::vector<LlrpRoSpecStatus> roSpecs() const;

  // Fault injection; each takes effect at once and the settings hold until changed.
  /// Unplugs (false) or plugs back (true) an antenna port: the client gets a
  /// READER_EVENT_NOTIFICATION with an AntennaEvent (unless it turned those events off) and no
  /// reads come from the port while it is unplugged. kNotFound for a port the reader lacks.
  Expected<void> setAntennaConnected(int antenna_port, bool connected);
  /// Closes the client's connection now, without a word (a cut cable); the next is accepted.
  void dropConnection();
  /// Switches the reader off (false) or on: off, the connection closes without a word and each
  /// connection attempt is closed at once, as by a reader that lost power or its cable.
  void setPowered(bool powered);
  /// A fault plan: after `after_rospec_starts` more START_ROSPECs (-1: none) the next one goes
  /// unanswered and the reader is off the network (setPowered(false)) or, when `silent`, stays
  /// connected and sends nothing more (setSilent(true)).
  void planFault(int after_rospec_starts, bool silent);
  /// Holds each RO_ACCESS_REPORT this long before sending it (other messages are not held).
  void setReportDelay(double delay_s);
  /// Sends nothing at all (no responses, reports, events or keepalives) while set; requests
  /// are still read and acted on, and the socket stays open.
  void setSilent(bool silent);
  /// Sends one RO_ACCESS_REPORT whose TagReportData claims more bytes than the message holds.
  void sendMalformedMessage();
  /// Sends a READER_EVENT_NOTIFICATION with a ReportBufferLevelWarning at this fill level.
  void sendReportBufferWarning(int fill_percent);
  /// Sends a READER_EVENT_NOTIFICATION with a ReportBufferOverflowErrorEvent.
  void sendReportBufferOverflow();

 private:
  struct Impl;
  explicit LlrpEmulator(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfgrasp::sim
