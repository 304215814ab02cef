// The only translation unit that sees Fast DDS and the fastddsgen-generated types.
#include "api/dds/bus.hpp"

#include <fmt/format.h>

#include <string>

#include "api/dds/participant.hpp"
#include "rfgrasp_msgs/msg/CellStatePubSubTypes.h"
#include "rfgrasp_msgs/msg/TagInventoryPubSubTypes.h"
#include "rfgrasp_msgs/msg/TaskEventPubSubTypes.h"

namespace rfgrasp::api::dds {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
namespace gen = rfgrasp_msgs::msg;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

namespace {

// ---- conversions between the plain structs and the generated types ----

gen::TaskEvent toIdl(const TaskEventMsg& m) {
  gen::TaskEvent s;
  s.cell_id(m.cell_id);
  s.seq(m.seq);
  s.type(m.type);
  s.task_id(m.task_id);
  s.task_kind(m.task_kind);
  s.state(m.state);
  s.phase(m.phase);
  s.message(m.message);
  s.data_json(m.data_json);
  s.at(m.at);
  s.stamp(timeToIdl(m.stamp));
  return s;
}

TaskEventMsg fromIdl(const gen::TaskEvent& s) {
  return {s.cell_id(), s.seq(),     s.type(),      s.task_id(), s.task_kind(),         s.state(),
          s.phase(),   s.message(), s.data_json(), s.at(),      timeFromIdl(s.stamp())};
}

gen::CellState toIdl(const CellStateMsg& m) {
  gen::CellState s;
  s.cell_id(m.cell_id);
  s.name(m.name);
  s.hardware(m.hardware);
  s.mode(m.mode);
  s.fault(m.fault);
  s.running_task(m.running_task);
  s.queued_tasks(m.queued_tasks);
  s.q_rad(m.q_rad);
  s.gripper_width_m(m.gripper_width_m);
  s.gripper_object_detected(m.gripper_object_detected);
  std::vector<gen::PluginVersion> plugins;
  for (const auto& p : m.plugins) {
    gen::PluginVersion v;
    v.slot(p.slot);
    v.name(p.name);
    v.version(p.version);
    v.build_id(p.build_id);
    v.loaded(p.loaded);
    plugins.push_back(std::move(v));
  }
  s.plugins(std::move(plugins));
  s.at(m.at);
  s.stamp(timeToIdl(m.stamp));
  return s;
}

CellStateMsg fromIdl(const gen::CellState& s) {
  CellStateMsg m;
  m.cell_id = s.cell_id();
  m.name = s.name();
  m.hardware = s.hardware();
  m.mode = s.mode();
  m.fault = s.fault();
  m.running_task = s.running_task();
  m.queued_tasks = s.queued_tasks();
  m.q_rad = s.q_rad();
  m.gripper_width_m = s.gripper_width_m();
  m.gripper_object_detected = s.gripper_object_detected();
  for (const auto& p : s.plugins()) {
    m.plugins.push_back({p.slot(), p.name(), p.version(), p.build_id(), p.loaded()});
  }
  m.at = s.at();
  m.stamp = timeFromIdl(s.stamp());
  return m;
}

gen::TagInventory toIdl(const TagInventoryMsg& m) {
  gen::TagInventory s;
  s.cell_id(m.cell_id);
  s.task_id(m.task_id);
  std::vector<gen::TagPosition> tags;
  for (const auto& t : m.tags) {
    gen::TagPosition p;
    p.epc(t.epc);
    p.class_name(t.class_name);
    p.p_w_m(t.p_W_m);
    p.sigma_m(t.sigma_m);
    p.read_count(t.read_count);
    tags.push_back(std::move(p));
  }
  s.tags(std::move(tags));
  s.at(m.at);
  s.stamp(timeToIdl(m.stamp));
  return s;
}

TagInventoryMsg fromIdl(const gen::TagInventory& s) {
  TagInventoryMsg m;
  m.cell_id = s.cell_id();
  m.task_id = s.task_id();
  for (const auto& p : s.tags()) {
    m.tags.push_back({p.epc(), p.class_name(), p.p_w_m(), p.sigma_m(), p.read_count()});
  }
  m.at = s.at();
  m.stamp = timeFromIdl(s.stamp());
  return m;
}

struct TopicQos {
  int depth;
};

TopicQos topicQos(const std::string& topic) {
  return {topic == kTaskEventsTopic ? kTaskEventsDepth : 1};
}

template <typename Q>
void applyQos(Q& q, const std::string& topic) {
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = topicQos(topic).depth;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Publisher

class Publisher::Impl {
 public:
  std::unique_ptr<WriterSet> set;
  fdds::DataWriter* events = nullptr;
  fdds::DataWriter* cell = nullptr;
  fdds::DataWriter* tags = nullptr;
};

Publisher::Publisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Publisher::~Publisher() = default;

Expected<std::unique_ptr<Publisher>> Publisher::create(const BusOptions& o) {
  auto set = WriterSet::create(o);
  if (!set) return std::unexpected(set.error());
  auto impl = std::make_unique<Impl>();
  impl->set = std::move(*set);
  const auto add = [&](const char* name, fdds::TopicDataType* type) {
    return impl->set->add(name, type, [name](fdds::DataWriterQos& q) { applyQos(q, name); });
  };
  auto events = add(kTaskEventsTopic, new gen::TaskEventPubSubType());
  if (!events) return std::unexpected(events.error());
  auto cell = add(kCellStateTopic, new gen::CellStatePubSubType());
  if (!cell) return std::unexpected(cell.error());
  auto tags = add(kTagsTopic, new gen::TagInventoryPubSubType());
  if (!tags) return std::unexpected(tags.error());
  impl->events = *events;
  impl->cell = *cell;
  impl->tags = *tags;
  return std::unique_ptr<Publisher>(new Publisher(std::move(impl)));
}

namespace {
template <typename Idl>
Expected<void> write(fdds::DataWriter* w, Idl sample, const char* topic) {
  if (!w->write(&sample)) {
    return fail(ErrorCode::kUnavailable, fmt::format("DDS write on {} failed", topic));
  }
  return {};
}
}  // namespace

Expected<void> Publisher::publish(const TaskEventMsg& m) {
  return write(impl_->events, toIdl(m), kTaskEventsTopic);
}
Expected<void> Publisher::publish(const CellStateMsg& m) {
  return write(impl_->cell, toIdl(m), kCellStateTopic);
}
Expected<void> Publisher::publish(const TagInventoryMsg& m) {
  return write(impl_->tags, toIdl(m), kTagsTopic);
}

bool Publisher::flush(double timeout_s) { return impl_->set->flush(timeout_s); }

int Publisher::matchedReaders(const char* topic) const { return impl_->set->matched(topic); }

// ---------------------------------------------------------------------------------------------
// Subscriber

class Subscriber::Impl {
 public:
  std::unique_ptr<ReaderSet> set;
};

Subscriber::Subscriber(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Subscriber::~Subscriber() = default;

Expected<std::unique_ptr<Subscriber>> Subscriber::create(const BusOptions& o,
                                                         SubscriberCallbacks cb) {
  auto set = ReaderSet::create(o);
  if (!set) return std::unexpected(set.error());
  auto impl = std::make_unique<Impl>();
  impl->set = std::move(*set);
  // Each topic's samples, converted, to its callback.
  const auto add = [&]<typename Idl, typename Msg>(const char* name, fdds::TopicDataType* type,
                                                   std::function<void(const Msg&)> fn, const Idl*) {
    return impl->set->add(
        name, type, [name](fdds::DataReaderQos& q) { applyQos(q, name); },
        takeListener<Idl>([fn](const Idl& s) { fn(fromIdl(s)); }));
  };
  if (cb.on_task_event) {
    auto ok = add(kTaskEventsTopic, new gen::TaskEventPubSubType(), std::move(cb.on_task_event),
                  static_cast<const gen::TaskEvent*>(nullptr));
    if (!ok) return std::unexpected(ok.error());
  }
  if (cb.on_cell_state) {
    auto ok = add(kCellStateTopic, new gen::CellStatePubSubType(), std::move(cb.on_cell_state),
                  static_cast<const gen::CellState*>(nullptr));
    if (!ok) return std::unexpected(ok.error());
  }
  if (cb.on_tags) {
    auto ok = add(kTagsTopic, new gen::TagInventoryPubSubType(), std::move(cb.on_tags),
                  static_cast<const gen::TagInventory*>(nullptr));
    if (!ok) return std::unexpected(ok.error());
  }
  return std::unique_ptr<Subscriber>(new Subscriber(std::move(impl)));
}

int Subscriber::matchedWriters(const char* topic) const { return impl_->set->matched(topic); }

}  // namespace rfgrasp::api::dds
