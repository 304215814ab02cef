#pragma once
// Internal to api/dds: the domain participant every writer and reader of rfgraspd's DDS side
// is created from (BusOptions: domain, loopback only), and topic registration. Sees Fast DDS.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "api/dds/bus.hpp"
#include "api/dds/messages.hpp"
#include "builtin_interfaces/msg/Time.h"
#include "core/common/error.hpp"

namespace rfgrasp::api::dds {

/// Deletes the participant with everything it created.
struct ParticipantDeleter {
  void operator()(eprosima::fastdds::dds::DomainParticipant* p) const;
};
using ParticipantPtr =
    std::unique_ptr<eprosima::fastdds::dds::DomainParticipant, ParticipantDeleter>;

Expected<ParticipantPtr> createParticipant(const BusOptions& options);

/// Registers `type` (taking it) and creates the topic `name` of it.
Expected<eprosima::fastdds::dds::Topic*> createTopic(eprosima::fastdds::dds::DomainParticipant& p,
                                                     const char* name,
                                                     eprosima::fastdds::dds::TopicDataType* type);

/// builtin_interfaces/msg/Time to and from its plain struct.
inline builtin_interfaces::msg::Time timeToIdl(const RosTime& t) {
  builtin_interfaces::msg::Time s;
  s.sec(t.sec);
  s.nanosec(t.nanosec);
  return s;
}
inline RosTime timeFromIdl(const builtin_interfaces::msg::Time& s) {
  return {s.sec(), s.nanosec()};
}

/// One participant's writers, by topic, from one publisher.
class WriterSet {
 public:
  /// Joins the domain as `options` say.
  static Expected<std::unique_ptr<WriterSet>> create(const BusOptions& options);
  /// A writer on `topic` of `type` (taken), with the publisher's default QoS as `qos` changes it.
  Expected<eprosima::fastdds::dds::DataWriter*> add(
      const char* topic, eprosima::fastdds::dds::TopicDataType* type,
      const std::function<void(eprosima::fastdds::dds::DataWriterQos&)>& qos);
  /// Readers matched on `topic` now (0 for a topic it does not write).
  [[nodiscard]] int matched(const char* topic) const;
  /// Waits up to `timeout_s` in all until every reliable reader acknowledged every writer's
  /// samples; false when the time ran out.
  bool flush(double timeout_s);

 private:
  ParticipantPtr participant_;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  std::vector<std::pair<std::string, eprosima::fastdds::dds::DataWriter*>> writers_;
};

/// One participant's readers, by topic, with the listeners they call (which outlive them).
class ReaderSet {
 public:
  static Expected<std::unique_ptr<ReaderSet>> create(const BusOptions& options);
  ~ReaderSet();
  Expected<void> add(const char* topic, eprosima::fastdds::dds::TopicDataType* type,
                     const std::function<void(eprosima::fastdds::dds::DataReaderQos&)>& qos,
                     std::unique_ptr<eprosima::fastdds::dds::DataReaderListener> listener);
  /// Writers matched on `topic` now.
  [[nodiscard]] int matched(const char* topic) const;

 private:
  ParticipantPtr participant_;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::vector<std::unique_ptr<eprosima::fastdds::dds::DataReaderListener>> listeners_;
  std::vector<std::pair<std::string, eprosima::fastdds::dds::DataReader*>> readers_;
};

/// Takes every sample of a reader and hands each valid one to `fn` (Fast DDS's listener thread).
template <typename Idl, typename Fn>
class TakeListener final : public eprosima::fastdds::dds::DataReaderListener {
 public:
  explicit TakeListener(Fn fn) : fn_(std::move(fn)) {}
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    Idl sample;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) fn_(sample);
    }
  }

 private:
  Fn fn_;
};

template <typename Idl, typename Fn>
std::unique_ptr<eprosima::fastdds::dds::DataReaderListener> takeListener(Fn fn) {
  return std::make_unique<TakeListener<Idl, Fn>>(std::move(fn));
}

}  // namespace rfgrasp::api::dds
