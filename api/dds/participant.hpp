#pragma once
// Internal to api/dds: the domain participant every writer and reader of rfgraspd's DDS side
// is created from (BusOptions: domain, loopback only), and topic registration. Sees Fast DDS.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <memory>
#include <utility>

#include "api/dds/bus.hpp"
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
