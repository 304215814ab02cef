#pragma once
// Internal to api/dds: the domain participant every writer and reader of rfgraspd's DDS side
// is created from (BusOptions: domain, loopback only), and topic registration. Sees Fast DDS.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <memory>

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

}  // namespace rfgrasp::api::dds
