#include "daemon/dds_bridge.hpp"

#include <spdlog/spdlog.h>

#include <chrono>

#include "api/codecs.hpp"
#include "api/dds/bus.hpp"

namespace rfgrasp::daemon {

namespace {
using Clock = std::chrono::steady_clock;
/// Events waiting for the bridge's thread beyond this are dropped (and counted): DDS is an
/// observer, so it must never hold the daemon's memory hostage. REST keeps every event.
constexpr std::size_t kMaxQueued = 10000;
/// After events, the state is sampled again this much later: some changes (busy -> idle)
/// land just after the event that announces them.
constexpr auto kSettle = std::chrono::milliseconds(100);
}  // namespace

Expected<std::unique_ptr<DdsBridge>> DdsBridge::start(api::Service& service,
                                                      const config::DdsConfig& config) {
  api::dds::BusOptions o;
  o.domain_id = config.domain_id;
  o.localhost_only = config.localhost_only;
  o.participant_name = "rfgraspd/" + config.cell_id;
  auto publisher = api::dds::Publisher::create(o);
  if (!publisher) return std::unexpected(publisher.error());
  return std::unique_ptr<DdsBridge>(new DdsBridge(service, config, std::move(*publisher)));
}

DdsBridge::DdsBridge(api::Service& service, const config::DdsConfig& config,
                     std::unique_ptr<api::dds::Publisher> publisher)
    : service_(service),
      cell_id_(config.cell_id),
      period_s_(config.cell_state_period_s),
      publisher_(std::move(publisher)) {
  subscription_ = service_.subscribe([this](const api::EventRecord& e) {
    {
      std::lock_guard lock(mutex_);
      if (queue_.size() >= kMaxQueued) {
        queue_.pop_front();
        if (dropped_++ % 1000 == 0) {
          spdlog::warn("DDS: the bridge is behind; {} event(s) dropped from DDS (REST has them)",
                       dropped_);
        }
      }
      queue_.push_back(e);
    }
    wake_.notify_one();
  });
  thread_ = std::thread([this] { loop(); });
}

DdsBridge::~DdsBridge() {
  subscription_.reset();  // no more events come in
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
  if (!publisher_->flush(1.0)) {
    spdlog::warn("DDS: some readers had not acknowledged the last samples when the daemon left");
  }
}

long DdsBridge::published() const {
  std::lock_guard lock(mutex_);
  return published_;
}

void DdsBridge::loop() {
  // What a restarted daemon already knows: its state and the last inventory (journaled).
  publishCellState(false);
  if (auto done = service_.tasks(engine::TaskState::kSucceeded, 200)) {
    for (const auto& t : *done) {
      if (t.spec.kind == engine::TaskKind::kInventory) {
        publishInventory(t.id);
        break;
      }
    }
  }
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s_));
  auto next_periodic = Clock::now() + period;
  constexpr auto kNever = Clock::time_point::max();
  auto recheck = kNever;  // when to sample the state again after events
  while (true) {
    std::deque<api::EventRecord> events;
    bool stopping = false;
    {
      std::unique_lock lock(mutex_);
      wake_.wait_until(lock, std::min(recheck, next_periodic),
                       [this] { return stopping_ || !queue_.empty(); });
      events.swap(queue_);
      stopping = stopping_;
    }
    for (const auto& e : events) {
      const auto msg = api::dds::toMessage(e, cell_id_);
      if (auto ok = publisher_->publish(msg); !ok) {
        spdlog::warn("DDS: event {}: {}", e.id, ok.error().message);
      }
      if (msg.type == "task.finished" && msg.state == "succeeded" && !msg.task_id.empty()) {
        auto t = service_.task(msg.task_id);
        if (t && t->spec.kind == engine::TaskKind::kInventory) publishInventory(msg.task_id);
      }
    }
    if (!events.empty()) {
      std::lock_guard lock(mutex_);
      published_ += static_cast<long>(events.size());
    }
    const auto now = Clock::now();
    if (now >= next_periodic || stopping) {
      publishCellState(false);
      next_periodic = now + period;
    } else if (!events.empty() || now >= recheck) {
      publishCellState(true);
    }
    if (!events.empty()) {
      recheck = now + kSettle;
    } else if (now >= recheck) {
      recheck = kNever;
    }
    if (stopping) return;
  }
}

void DdsBridge::publishCellState(bool only_if_changed) {
  auto cell = service_.cell();
  if (!cell) {
    spdlog::warn("DDS: cell state: {}", cell.error().message);
    return;
  }
  auto plugins = service_.plugins();
  auto msg =
      api::dds::toMessage(*cell, plugins ? *plugins : std::vector<api::PluginStatus>{}, cell_id_);
  msg.at = api::nowRfc3339();
  if (only_if_changed && last_state_ && msg.sameStateAs(*last_state_)) return;
  if (auto ok = publisher_->publish(msg); !ok) {
    spdlog::warn("DDS: cell state: {}", ok.error().message);
    return;
  }
  last_state_ = std::move(msg);
}

void DdsBridge::publishInventory(const std::string& task_id) {
  auto tags = service_.tags();
  if (!tags) return;  // no inventory yet
  auto msg = api::dds::toMessage(*tags, task_id, cell_id_);
  msg.at = api::nowRfc3339();
  if (auto ok = publisher_->publish(msg); !ok) spdlog::warn("DDS: tags: {}", ok.error().message);
}

}  // namespace rfgrasp::daemon
