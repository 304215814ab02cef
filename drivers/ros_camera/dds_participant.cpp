#include "drivers/ros_camera/dds_participant.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fmt/format.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

namespace rfgrasp::drivers::ros_camera {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

void ParticipantDeleter::operator()(fdds::DomainParticipant* p) const {
  if (p == nullptr) return;
  p->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
}

Expected<ParticipantPtr> createParticipant(int domain_id, bool localhost_only,
                                           const std::string& name, const std::string& who) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  qos.name(name);
  if (localhost_only) {
    qos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    udp->maxInitialPeersRange = 32;
    // An image is a megabyte in fragments: buffers that hold a few of them.
    udp->sendBufferSize = 8 << 20;
    udp->receiveBufferSize = 8 << 20;
    qos.transport().user_transports.push_back(udp);
    rtps::Locator_t peer;
    peer.kind = LOCATOR_KIND_UDPv4;
    rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
    qos.wire_protocol().builtin.initialPeersList.push_back(peer);
  }
  ParticipantPtr p(factory->create_participant(static_cast<fdds::DomainId_t>(domain_id), qos));
  if (!p) {
    return fail(ErrorCode::kUnavailable,
                fmt::format("{}: could not join DDS domain {}", who, domain_id));
  }
  return p;
}

}  // namespace rfgrasp::drivers::ros_camera
