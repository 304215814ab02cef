// The only translation unit that sees Fast DDS and the fastddsgen-generated types.
#include "api/dds/bus.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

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

builtin_interfaces::msg::Time toIdl(const RosTime& t) {
  builtin_interfaces::msg::Time s;
  s.sec(t.sec);
  s.nanosec(t.nanosec);
  return s;
}

RosTime fromIdl(const builtin_interfaces::msg::Time& s) { return {s.sec(), s.nanosec()}; }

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
  s.stamp(toIdl(m.stamp));
  return s;
}

TaskEventMsg fromIdl(const gen::TaskEvent& s) {
  return {s.cell_id(), s.seq(),     s.type(),      s.task_id(), s.task_kind(),     s.state(),
          s.phase(),   s.message(), s.data_json(), s.at(),      fromIdl(s.stamp())};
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
  s.stamp(toIdl(m.stamp));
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
  m.stamp = fromIdl(s.stamp());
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
  s.stamp(toIdl(m.stamp));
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
  m.stamp = fromIdl(s.stamp());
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
  ParticipantPtr participant;
  fdds::DataWriter* events = nullptr;
  fdds::DataWriter* cell = nullptr;
  fdds::DataWriter* tags = nullptr;

  [[nodiscard]] fdds::DataWriter* writer(const char* topic) const {
    if (std::strcmp(topic, kTaskEventsTopic) == 0) return events;
    if (std::strcmp(topic, kCellStateTopic) == 0) return cell;
    if (std::strcmp(topic, kTagsTopic) == 0) return tags;
    return nullptr;
  }
};

Publisher::Publisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Publisher::~Publisher() = default;

Expected<std::unique_ptr<Publisher>> Publisher::create(const BusOptions& o) {
  auto participant = createParticipant(o);
  if (!participant) return std::unexpected(participant.error());
  auto impl = std::make_unique<Impl>();
  impl->participant = std::move(*participant);
  fdds::DomainParticipant& p = *impl->participant;
  fdds::Publisher* pub = p.create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  if (pub == nullptr) return fail(ErrorCode::kInternal, "could not create a DDS publisher");
  auto makeWriter = [&](const char* name,
                        fdds::TopicDataType* type) -> Expected<fdds::DataWriter*> {
    auto topic = createTopic(p, name, type);
    if (!topic) return std::unexpected(topic.error());
    fdds::DataWriterQos q = pub->get_default_datawriter_qos();
    applyQos(q, name);
    fdds::DataWriter* w = pub->create_datawriter(*topic, q);
    if (w == nullptr) {
      return fail(ErrorCode::kInternal, fmt::format("could not create a DDS writer on {}", name));
    }
    return w;
  };
  auto events = makeWriter(kTaskEventsTopic, new gen::TaskEventPubSubType());
  if (!events) return std::unexpected(events.error());
  auto cell = makeWriter(kCellStateTopic, new gen::CellStatePubSubType());
  if (!cell) return std::unexpected(cell.error());
  auto tags = makeWriter(kTagsTopic, new gen::TagInventoryPubSubType());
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

bool Publisher::flush(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  bool all = true;
  for (fdds::DataWriter* w : {impl_->events, impl_->cell, impl_->tags}) {
    const double left_s = std::max(
        0.0, std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count());
    const auto whole = static_cast<std::int32_t>(left_s);
    const auto nanos = static_cast<std::uint32_t>((left_s - whole) * 1e9);
    all = w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(whole, nanos)) ==
              ReturnCode::RETCODE_OK &&
          all;
  }
  return all;
}

int Publisher::matchedReaders(const char* topic) const {
  fdds::DataWriter* w = impl_->writer(topic);
  if (w == nullptr) return 0;
  fdds::PublicationMatchedStatus s;
  if (w->get_publication_matched_status(s) != ReturnCode::RETCODE_OK) return 0;
  return s.current_count;
}

// ---------------------------------------------------------------------------------------------
// Subscriber

namespace {

/// Takes every sample of one topic and hands the valid ones to a callback.
template <typename Idl, typename Msg>
class ReaderListener final : public fdds::DataReaderListener {
 public:
  explicit ReaderListener(std::function<void(const Msg&)> fn) : fn_(std::move(fn)) {}
  void on_data_available(fdds::DataReader* reader) override {
    Idl sample;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode::RETCODE_OK) {
      if (info.valid_data) fn_(fromIdl(sample));
    }
  }

 private:
  std::function<void(const Msg&)> fn_;
};

}  // namespace

class Subscriber::Impl {
 public:
  ~Impl() {
    // The readers must go before the listeners they point to.
    participant.reset();
  }
  ParticipantPtr participant;
  std::vector<std::unique_ptr<fdds::DataReaderListener>> listeners;
  std::vector<std::pair<std::string, fdds::DataReader*>> readers;
};

Subscriber::Subscriber(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Subscriber::~Subscriber() = default;

Expected<std::unique_ptr<Subscriber>> Subscriber::create(const BusOptions& o,
                                                         SubscriberCallbacks cb) {
  auto participant = createParticipant(o);
  if (!participant) return std::unexpected(participant.error());
  auto impl = std::make_unique<Impl>();
  impl->participant = std::move(*participant);
  fdds::DomainParticipant& p = *impl->participant;
  fdds::Subscriber* sub = p.create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (sub == nullptr) return fail(ErrorCode::kInternal, "could not create a DDS subscriber");
  auto makeReader = [&](const char* name, fdds::TopicDataType* type,
                        std::unique_ptr<fdds::DataReaderListener> listener) -> Expected<void> {
    auto topic = createTopic(p, name, type);
    if (!topic) return std::unexpected(topic.error());
    fdds::DataReaderQos q = sub->get_default_datareader_qos();
    applyQos(q, name);
    fdds::DataReader* r = sub->create_datareader(*topic, q, listener.get());
    if (r == nullptr) {
      return fail(ErrorCode::kInternal, fmt::format("could not create a DDS reader on {}", name));
    }
    impl->listeners.push_back(std::move(listener));
    impl->readers.emplace_back(name, r);
    return {};
  };
  if (cb.on_task_event) {
    auto ok = makeReader(kTaskEventsTopic, new gen::TaskEventPubSubType(),
                         std::make_unique<ReaderListener<gen::TaskEvent, TaskEventMsg>>(
                             std::move(cb.on_task_event)));
    if (!ok) return std::unexpected(ok.error());
  }
  if (cb.on_cell_state) {
    auto ok = makeReader(kCellStateTopic, new gen::CellStatePubSubType(),
                         std::make_unique<ReaderListener<gen::CellState, CellStateMsg>>(
                             std::move(cb.on_cell_state)));
    if (!ok) return std::unexpected(ok.error());
  }
  if (cb.on_tags) {
    auto ok = makeReader(kTagsTopic, new gen::TagInventoryPubSubType(),
                         std::make_unique<ReaderListener<gen::TagInventory, TagInventoryMsg>>(
                             std::move(cb.on_tags)));
    if (!ok) return std::unexpected(ok.error());
  }
  return std::unique_ptr<Subscriber>(new Subscriber(std::move(impl)));
}

int Subscriber::matchedWriters(const char* topic) const {
  for (const auto& [name, r] : impl_->readers) {
    if (name != topic) continue;
    fdds::SubscriptionMatchedStatus s;
    if (r->get_subscription_matched_status(s) != ReturnCode::RETCODE_OK) return 0;
    return s.current_count;
  }
  return 0;
}

}  // namespace rfgrasp::api::dds
