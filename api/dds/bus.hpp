#pragma once
// rfgraspd's DDS side (Fast DDS 2.9), behind a header free of Fast DDS: a Publisher that writes
// the cell's task events, state and tags, and a Subscriber that reads them (tests, a bridge).
//
// Topics (ROS 2 naming: a ROS 2 node sees /rfgrasp/task_events etc. of the rfgrasp_msgs types):
//   rt/rfgrasp/task_events  rfgrasp_msgs::msg::dds_::TaskEvent_     reliable, transient local, keep
//   last 100 rt/rfgrasp/cell_state   rfgrasp_msgs::msg::dds_::CellState_     reliable, transient
//   local, keep last 1 rt/rfgrasp/tags         rfgrasp_msgs::msg::dds_::TagInventory_  reliable,
//   transient local, keep last 1
// Every cell of a fleet writes the same topics; cell_id tells them apart. Transient local means
// a late joiner asking for it gets each cell's last state and inventory and its recent events;
// readers asking for volatile durability match too.

#include <functional>
#include <memory>
#include <string>

#include "api/dds/messages.hpp"
#include "core/common/error.hpp"

namespace rfgrasp::api::dds {

inline constexpr const char* kTaskEventsTopic = "rt/rfgrasp/task_events";
inline constexpr const char* kCellStateTopic = "rt/rfgrasp/cell_state";
inline constexpr const char* kTagsTopic = "rt/rfgrasp/tags";
/// Writer history of the events topic (what a transient-local late joiner can get).
inline constexpr int kTaskEventsDepth = 100;

struct BusOptions {
  int domain_id = 0;  ///< 0..232 (the ROS_DOMAIN_ID of ROS 2)
  std::string participant_name = "rfgraspd";
  /// Discovery and data on this host only: UDP on 127.0.0.1 with the loopback as initial peer
  /// (no multicast needed, so it works with no network at all), like ROS_LOCALHOST_ONLY=1.
  /// Off: Fast DDS's default transports (UDPv4 on every interface + shared memory) and
  /// multicast discovery, for subscribers elsewhere on the network.
  bool localhost_only = true;
};

/// Writes the three topics from one domain participant. Thread-safe: any thread may publish.
class Publisher {
 public:
  /// Creates the participant, topics and writers; fails with a message naming the domain and
  /// what could not be created (e.g. the domain id is out of range, no transport could open).
  static Expected<std::unique_ptr<Publisher>> create(const BusOptions& options);
  ~Publisher();
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  Expected<void> publish(const TaskEventMsg& event);
  Expected<void> publish(const CellStateMsg& state);
  Expected<void> publish(const TagInventoryMsg& tags);
  /// Waits up to `timeout_s` until every matched reliable reader has acknowledged what was
  /// written (before leaving the domain, so that the last samples are not lost). False when
  /// the time ran out.
  bool flush(double timeout_s);
  /// Readers currently matched on each topic (for logs and tests).
  [[nodiscard]] int matchedReaders(const char* topic) const;

 private:
  class Impl;
  explicit Publisher(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Called from Fast DDS's listener thread, one sample at a time per topic.
struct SubscriberCallbacks {
  std::function<void(const TaskEventMsg&)> on_task_event;
  std::function<void(const CellStateMsg&)> on_cell_state;
  std::function<void(const TagInventoryMsg&)> on_tags;
};

/// Reads the three topics (reliable, transient local: it gets the writers' kept history).
/// Topics whose callback is empty are not subscribed.
class Subscriber {
 public:
  static Expected<std::unique_ptr<Subscriber>> create(const BusOptions& options,
                                                      SubscriberCallbacks callbacks);
  ~Subscriber();
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;
  /// Writers currently matched on a topic.
  [[nodiscard]] int matchedWriters(const char* topic) const;

 private:
  class Impl;
  explicit Subscriber(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rfgrasp::api::dds
