#include "api/dds/participant.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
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

Expected<std::unique_ptr<WriterSet>> WriterSet::create(const BusOptions& options) {
  auto participant = createParticipant(options);
  if (!participant) return std::unexpected(participant.error());
  auto set = std::make_unique<WriterSet>();
  set->participant_ = std::move(*participant);
  set->publisher_ = set->participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  if (set->publisher_ == nullptr) {
    return fail(ErrorCode::kInternal, "could not create a DDS publisher");
  }
  return set;
}

Expected<fdds::DataWriter*> WriterSet::add(const char* name, fdds::TopicDataType* type,
                                           const std::function<void(fdds::DataWriterQos&)>& qos) {
  auto topic = createTopic(*participant_, name, type);
  if (!topic) return std::unexpected(topic.error());
  fdds::DataWriterQos q = publisher_->get_default_datawriter_qos();
  qos(q);
  fdds::DataWriter* w = publisher_->create_datawriter(*topic, q);
  if (w == nullptr) {
    return fail(ErrorCode::kInternal, fmt::format("could not create a DDS writer on {}", name));
  }
  writers_.emplace_back(name, w);
  return w;
}

int WriterSet::matched(const char* topic) const {
  for (const auto& [name, w] : writers_) {
    if (name != topic) continue;
    fdds::PublicationMatchedStatus s;
    return w->get_publication_matched_status(s) == ReturnCode::RETCODE_OK ? s.current_count : 0;
  }
  return 0;
}

bool WriterSet::flush(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  bool all = true;
  for (const auto& [name, w] : writers_) {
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

Expected<std::unique_ptr<ReaderSet>> ReaderSet::create(const BusOptions& options) {
  auto participant = createParticipant(options);
  if (!participant) return std::unexpected(participant.error());
  auto set = std::make_unique<ReaderSet>();
  set->participant_ = std::move(*participant);
  set->subscriber_ = set->participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (set->subscriber_ == nullptr) {
    return fail(ErrorCode::kInternal, "could not create a DDS subscriber");
  }
  return set;
}

ReaderSet::~ReaderSet() { participant_.reset(); }  // the readers go before their listeners

Expected<void> ReaderSet::add(const char* name, fdds::TopicDataType* type,
                              const std::function<void(fdds::DataReaderQos&)>& qos,
                              std::unique_ptr<fdds::DataReaderListener> listener) {
  auto topic = createTopic(*participant_, name, type);
  if (!topic) return std::unexpected(topic.error());
  fdds::DataReaderQos q = subscriber_->get_default_datareader_qos();
  qos(q);
  fdds::DataReader* r = subscriber_->create_datareader(*topic, q, listener.get());
  if (r == nullptr) {
    return fail(ErrorCode::kInternal, fmt::format("could not create a DDS reader on {}", name));
  }
  listeners_.push_back(std::move(listener));
  readers_.emplace_back(name, r);
  return {};
}

int ReaderSet::matched(const char* topic) const {
  for (const auto& [name, r] : readers_) {
    if (name != topic) continue;
    fdds::SubscriptionMatchedStatus s;
    return r->get_subscription_matched_status(s) == ReturnCode::RETCODE_OK ? s.current_count : 0;
  }
  return 0;
}

}  // namespace rfgrasp::api::dds
