#pragma once
// What the emulator's tests share: a scripted reader behind the emulator, a connected raw
// client, and the client requests written out byte by byte from the LLRP 1.0.1 layouts.

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <thread>

#include "core/hw/testing/fakes.hpp"
#include "sim/llrp_emulator/llrp_emulator.hpp"
#include "sim/llrp_emulator/test/llrp_test_client.hpp"

namespace rfgrasp::sim::llrp_test {

inline constexpr std::uint32_t kImpinj = 25882;
// TagReportContentSelector: AntennaID, ChannelIndex, PeakRSSI, FirstSeenTimestamp.
inline constexpr std::uint16_t kSelectAntennaChannelRssiFirstSeen = 0x1E00;

/// An ROReportSpec: trigger, N, content selector bits, and the Impinj phase/RSSI switches.
inline Bytes reportSpec(std::uint8_t trigger, std::uint16_t n, std::uint16_t bits,
                        bool impinj = true) {
  Bytes head;
  be8(head, trigger);
  be16(head, n);
  Bytes sel;
  be16(sel, bits);
  Bytes on;
  be16(on, 1);
  Bytes body = cat({head, tlv(238, sel)});
  if (impinj) {
    body =
        cat({body, customParam(kImpinj, 50,
                               cat({customParam(kImpinj, 52, on), customParam(kImpinj, 53, on)}))});
  }
  return tlv(237, body);
}

inline Bytes keepaliveSpec(std::uint32_t period_ms) {
  Bytes v;
  be8(v, 1);
  be32(v, period_ms);
  return tlv(220, v);
}

inline Bytes antennaConfiguration(std::uint16_t id) {
  Bytes v;
  be16(v, id);
  return tlv(222, v);
}

/// SET_READER_CONFIG's body: ResetToFactoryDefault, then the parameters.
inline Bytes setReaderConfig(bool reset, const Bytes& params) {
  Bytes b;
  be8(b, reset ? 0x80 : 0x00);
  return cat({b, params});
}

/// The ROSpec shapes the tests use.
struct RoSpecShape {
  std::uint32_t id = 1;
  std::uint8_t start = 0;  ///< 0 null, 1 immediate
  std::uint8_t stop = 0;   ///< 0 null, 1 duration
  std::uint32_t duration_ms = 0;
  std::vector<std::uint16_t> antennas = {0};
  std::uint8_t ai_stop = 0;
  std::uint32_t ai_duration_ms = 0;
  std::optional<Bytes> report;  ///< an ROReportSpec parameter
};

/// ADD_ROSPEC's body.
inline Bytes addRoSpec(const RoSpecShape& s) {
  Bytes head;
  be32(head, s.id);
  be8(head, 0);  // priority
  be8(head, 0);  // Disabled
  Bytes start, stop;
  be8(start, s.start);
  be8(stop, s.stop);
  be32(stop, s.duration_ms);
  Bytes ai;
  be16(ai, static_cast<std::uint16_t>(s.antennas.size()));
  for (auto a : s.antennas) be16(ai, a);
  Bytes ai_stop, inventory;
  be8(ai_stop, s.ai_stop);
  be32(ai_stop, s.ai_duration_ms);
  be16(inventory, 7);  // InventoryParameterSpecID
  be8(inventory, 1);   // EPCGlobalClass1Gen2
  ai = cat({ai, tlv(184, ai_stop), tlv(186, inventory)});
  Bytes spec = cat({head, tlv(178, cat({tlv(179, start), tlv(182, stop)})), tlv(183, ai)});
  if (s.report) spec = cat({spec, *s.report});
  return tlv(177, spec);
}

inline Bytes roSpecId(std::uint32_t id) {
  Bytes b;
  be32(b, id);
  return b;
}

/// One TagReportData as the tests read it.
struct TagReport {
  Bytes epc;
  std::optional<std::uint16_t> antenna, channel, phase;
  std::optional<std::int8_t> rssi_dbm;
  std::optional<std::int16_t> impinj_rssi_cdbm;
  std::optional<std::uint64_t> first_seen_us;
  std::optional<std::uint32_t> rospec_id;
};

inline std::vector<TagReport> tagReports(const RawMessage& report) {
  std::vector<TagReport> out;
  for (const auto& trd : params(report.body)) {
    if (trd.type != 240) continue;
    TagReport t;
    for (const auto& p : params(trd.value)) {
      if (p.tv && p.type == 13) t.epc = p.value;
      if (p.tv && p.type == 1) t.antenna = rd16(p.value, 0);
      if (p.tv && p.type == 7) t.channel = rd16(p.value, 0);
      if (p.tv && p.type == 6) t.rssi_dbm = static_cast<std::int8_t>(p.value[0]);
      if (p.tv && p.type == 2) t.first_seen_us = rd64(p.value, 0);
      if (p.tv && p.type == 9) t.rospec_id = rd32(p.value, 0);
      if (p.type == 1023 && p.vendor == kImpinj && p.subtype == 56) t.phase = rd16(p.value, 0);
      if (p.type == 1023 && p.vendor == kImpinj && p.subtype == 57) {
        t.impinj_rssi_cdbm = static_cast<std::int16_t>(rd16(p.value, 0));
      }
    }
    out.push_back(std::move(t));
  }
  return out;
}

inline double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Polls `done` until it holds or `timeout_s` passes.
inline bool eventually(const std::function<bool()>& done, double timeout_s = 2.0) {
  const auto t0 = std::chrono::steady_clock::now();
  while (secondsSince(t0) < timeout_s) {
    if (done()) return true;
    std::this_thread::yield();
  }
  return done();
}

inline std::vector<hw::AntennaInfo> fourAntennas() {
  std::vector<hw::AntennaInfo> a(4);
  for (int i = 0; i < 4; ++i) a[static_cast<std::size_t>(i)].port = i + 1;
  return a;
}

/// An emulator over a scripted reader of four antennas, and a client connected to it.
class LlrpFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    options_.port = 0;
    options_.read_slice_s = 0.02;
  }

  void start() {
    auto e = LlrpEmulator::start(reader_, options_);
    ASSERT_TRUE(e) << e.error().message;
    emu_ = std::move(*e);
  }

  /// A connected client whose connection event has been read.
  std::unique_ptr<TestClient> connect() {
    auto c = TestClient::connect(emu_->port());
    EXPECT_TRUE(c);
    if (!c) return nullptr;
    auto event = c->receiveType(63);
    EXPECT_TRUE(event);
    return c;
  }

  /// Sends a request and returns the response of `response_type`.
  RawMessage request(TestClient& c, std::uint16_t type, const Bytes& body,
                     std::uint16_t response_type) {
    const std::uint32_t id = next_id_++;
    EXPECT_TRUE(c.send(type, id, body));
    auto r = c.receiveType(response_type);
    EXPECT_TRUE(r) << "no response " << response_type << " to " << type;
    if (!r) return {};
    EXPECT_EQ(r->id, id);
    return *r;
  }

  void enableExtensions(TestClient& c) {
    Bytes body;
    be32(body, kImpinj);
    be8(body, 21);
    be32(body, 0);
    ASSERT_TRUE(c.send(1023, next_id_++, body));
    auto r = c.receiveType(1023);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->subtype, 22);
    EXPECT_EQ(statusCode(*r), 0);
  }

  /// ADD_ROSPEC, then ENABLE_ROSPEC, each answered with success.
  void addAndEnable(TestClient& c, const RoSpecShape& shape) {
    EXPECT_EQ(statusCode(request(c, 20, addRoSpec(shape), 30)), 0);
    EXPECT_EQ(statusCode(request(c, 24, roSpecId(shape.id), 34)), 0);
  }

  std::optional<LlrpRoSpecState> state(std::uint32_t id) const {
    for (const auto& s : emu_->roSpecs()) {
      if (s.id == id) return s.state;
    }
    return std::nullopt;
  }

  hw::testing::FakeRfReader reader_{fourAntennas()};
  LlrpEmulatorOptions options_;
  std::unique_ptr<LlrpEmulator> emu_;
  std::uint32_t next_id_ = 100;
};

}  // namespace rfgrasp::sim::llrp_test
