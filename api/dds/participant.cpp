#include "api/dds/participant.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fmt/format.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

namespace rfgrasp::api::dds {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

void ParticipantDeleter::operator()(fdds::DomainParticipant* p) const {
  if (p == nullptr) return;
  p->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
}

namespace {

/// How many participants of one domain on this host a loopback-only participant reaches by
/// its initial announcements (each costs a datagram per announcement period).
constexpr std::uint32_t kLoopbackParticipants = 32;

}  // namespace

Expected<ParticipantPtr> createParticipant(const BusOptions& o) {
  // The DDS spec allows 0..232 with the default port mapping (7400 + 250 * domain).
  if (o.domain_id < 0 || o.domain_id > 232) {
    return fail(ErrorCode::kInvalidArgument,
                fmt::format("DDS domain id {} is out of range; expected 0..232", o.domain_id));
  }
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  qos.name(o.participant_name);
  if (o.localhost_only) {
    // UDP on the loopback only, and the loopback as the initial peer: a locator without a
    // port stands for the well-known discovery ports of the first participants of the domain
    // on that host, so discovery needs no multicast (which the loopback may not carry).
    qos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    // Fast DDS numbers a process's participants 0, 1, 2, ... and a host's processes take the
    // next free numbers: announce to the first kLoopbackParticipants of them, not only 4.
    udp->maxInitialPeersRange = kLoopbackParticipants;
    qos.transport().user_transports.push_back(udp);
    rtps::Locator_t peer;
    peer.kind = LOCATOR_KIND_UDPv4;
    rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
    qos.wire_protocol().builtin.initialPeersList.push_back(peer);
  }
  ParticipantPtr p(factory->create_participant(static_cast<fdds::DomainId_t>(o.domain_id), qos));
  if (!p) {
    return fail(ErrorCode::kUnavailable,
                fmt::format("could not create a DDS participant on domain {} ({}); see Fast DDS's "
                            "log above for the transport that failed",
                            o.domain_id, o.localhost_only ? "localhost only" : "all interfaces"));
  }
  return p;
}

Expected<fdds::Topic*> createTopic(fdds::DomainParticipant& p, const char* name,
                                   fdds::TopicDataType* type) {
  fdds::TypeSupport ts(type);
  if (ts.register_type(&p) != ReturnCode::RETCODE_OK) {
    return fail(ErrorCode::kInternal,
                fmt::format("could not register the DDS type {}", ts.get_type_name()));
  }
  fdds::Topic* topic = p.create_topic(name, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) {
    return fail(ErrorCode::kInternal, fmt::format("could not create the DDS topic {}", name));
  }
  return topic;
}

}  // namespace rfgrasp::api::dds
