#pragma once
// Relays the daemon onto DDS (api/dds): every event of the task service's stream goes to
// rt/rfgrasp/task_events, the cell's state to rt/rfgrasp/cell_state when it changes and every
// period, and the last successful inventory to rt/rfgrasp/tags. The bridge writes from a thread
// of its own, so a task's progress never waits on DDS.

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "api/dds/messages.hpp"
#include "api/service.hpp"
#include "core/common/error.hpp"
#include "core/config/cell_config.hpp"

namespace rfgrasp::api::dds {
class Publisher;
}

namespace rfgrasp::daemon {

class DdsBridge {
 public:
  /// Starts DDS as `config` says (domain, cell id, loopback only) and subscribes to the
  /// service's events. Fails, saying why, when the publisher cannot be created.
  static Expected<std::unique_ptr<DdsBridge>> start(api::Service& service,
                                                    const config::DdsConfig& config);
  /// Stops: publishes what is still queued and a last cell state, waits (bounded) for
  /// reliable readers to acknowledge, then leaves the domain.
  ~DdsBridge();
  DdsBridge(const DdsBridge&) = delete;
  DdsBridge& operator=(const DdsBridge&) = delete;

  /// Events handed to DDS since start (for logs and tests).
  [[nodiscard]] long published() const;

 private:
  DdsBridge(api::Service& service, const config::DdsConfig& config,
            std::unique_ptr<api::dds::Publisher> publisher);
  void loop();
  void publishCellState(bool only_if_changed);
  void publishInventory(const std::string& task_id);

  api::Service& service_;
  const std::string cell_id_;
  const double period_s_;
  std::unique_ptr<api::dds::Publisher> publisher_;
  std::unique_ptr<api::Subscription> subscription_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<api::EventRecord> queue_;
  bool stopping_ = false;
  long dropped_ = 0;
  long published_ = 0;
  std::thread thread_;

  std::optional<api::dds::CellStateMsg> last_state_;  ///< the bridge's thread's only
};

}  // namespace rfgrasp::daemon
