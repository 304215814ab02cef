// rt/rfgrasp/markers with the ROS 2 standard visualization_msgs/MarkerArray (drivers/ros_msgs).
#include "api/dds/markers.hpp"

#include <fmt/format.h>

#include "api/dds/participant.hpp"
#include "visualization_msgs/msg/MarkerArrayPubSubTypes.h"

namespace rfgrasp::api::dds {

namespace fdds = eprosima::fastdds::dds;
namespace vis = visualization_msgs::msg;

namespace {

vis::MarkerArray toIdl(const std::vector<MarkerMsg>& ms) {
  vis::MarkerArray a;
  for (const auto& m : ms) {
    vis::Marker x;
    x.header().stamp().sec(m.stamp.sec);
    x.header().stamp().nanosec(m.stamp.nanosec);
    x.header().frame_id(m.frame_id);
    x.ns(m.ns);
    x.id(m.id);
    x.type(m.type);
    x.action(m.action);
    x.pose().position().x(m.position[0]);
    x.pose().position().y(m.position[1]);
    x.pose().position().z(m.position[2]);
    x.pose().orientation().x(m.orientation_xyzw[0]);
    x.pose().orientation().y(m.orientation_xyzw[1]);
    x.pose().orientation().z(m.orientation_xyzw[2]);
    x.pose().orientation().w(m.orientation_xyzw[3]);
    x.scale().x(m.scale[0]);
    x.scale().y(m.scale[1]);
    x.scale().z(m.scale[2]);
    x.color().r(m.color_rgba[0]);
    x.color().g(m.color_rgba[1]);
    x.color().b(m.color_rgba[2]);
    x.color().a(m.color_rgba[3]);
    for (const auto& p : m.points) {
      geometry_msgs::msg::Point q;
      q.x(p[0]);
      q.y(p[1]);
      q.z(p[2]);
      x.points().push_back(q);
    }
    x.text(m.text);
    a.markers().push_back(std::move(x));
  }
  return a;
}

std::vector<MarkerMsg> fromIdl(const vis::MarkerArray& a) {
  std::vector<MarkerMsg> out;
  for (const auto& x : a.markers()) {
    MarkerMsg m;
    m.stamp = {x.header().stamp().sec(), x.header().stamp().nanosec()};
    m.frame_id = x.header().frame_id();
    m.ns = x.ns();
    m.id = x.id();
    m.type = x.type();
    m.action = x.action();
    const auto& p = x.pose().position();
    const auto& q = x.pose().orientation();
    m.position = {p.x(), p.y(), p.z()};
    m.orientation_xyzw = {q.x(), q.y(), q.z(), q.w()};
    m.scale = {x.scale().x(), x.scale().y(), x.scale().z()};
    m.color_rgba = {x.color().r(), x.color().g(), x.color().b(), x.color().a()};
    for (const auto& pt : x.points()) m.points.push_back({pt.x(), pt.y(), pt.z()});
    m.text = x.text();
    out.push_back(std::move(m));
  }
  return out;
}

template <typename Q>
void applyQos(Q& q) {
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
}

}  // namespace

class MarkerPublisher::Impl {
 public:
  std::unique_ptr<WriterSet> set;
  fdds::DataWriter* writer = nullptr;
};

MarkerPublisher::MarkerPublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MarkerPublisher::~MarkerPublisher() = default;

Expected<std::unique_ptr<MarkerPublisher>> MarkerPublisher::create(const BusOptions& o) {
  auto set = WriterSet::create(o);
  if (!set) return std::unexpected(set.error());
  auto impl = std::make_unique<Impl>();
  impl->set = std::move(*set);
  auto w = impl->set->add(kMarkersTopic, new vis::MarkerArrayPubSubType(),
                          [](fdds::DataWriterQos& q) { applyQos(q); });
  if (!w) return std::unexpected(w.error());
  impl->writer = *w;
  return std::unique_ptr<MarkerPublisher>(new MarkerPublisher(std::move(impl)));
}

Expected<void> MarkerPublisher::publish(const std::vector<MarkerMsg>& markers) {
  auto sample = toIdl(markers);
  if (!impl_->writer->write(&sample)) {
    return fail(ErrorCode::kUnavailable, fmt::format("DDS write on {} failed", kMarkersTopic));
  }
  return {};
}

int MarkerPublisher::matchedReaders() const { return impl_->set->matched(kMarkersTopic); }

class MarkerSubscriber::Impl {
 public:
  std::unique_ptr<ReaderSet> set;
};

MarkerSubscriber::MarkerSubscriber(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MarkerSubscriber::~MarkerSubscriber() = default;

Expected<std::unique_ptr<MarkerSubscriber>> MarkerSubscriber::create(
    const BusOptions& o, std::function<void(const std::vector<MarkerMsg>&)> on_markers) {
  auto set = ReaderSet::create(o);
  if (!set) return std::unexpected(set.error());
  auto impl = std::make_unique<Impl>();
  impl->set = std::move(*set);
  auto ok = impl->set->add(
      kMarkersTopic, new vis::MarkerArrayPubSubType(), [](fdds::DataReaderQos& q) { applyQos(q); },
      takeListener<vis::MarkerArray>(
          [f = std::move(on_markers)](const vis::MarkerArray& a) { f(fromIdl(a)); }));
  if (!ok) return std::unexpected(ok.error());
  return std::unique_ptr<MarkerSubscriber>(new MarkerSubscriber(std::move(impl)));
}

}  // namespace rfgrasp::api::dds
