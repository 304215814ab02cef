// The emulator's fault injection, as a driver would see it on the wire.

#include "sim/llrp_emulator/test/llrp_fixture.hpp"

namespace rfgrasp::sim::llrp_test {
namespace {

hw::TagRead readOn(int antenna) {
  hw::TagRead r;
  r.epc[11] = static_cast<std::uint8_t>(antenna);
  r.antenna = antenna;
  r.frequency_hz = 903.25e6;
  r.rssi_dbm = -50.0;
  return r;
}

// The one event a READER_EVENT_NOTIFICATION carries after its timestamp.
std::optional<RawParam> eventOf(const RawMessage& m) {
  const auto data = params(m.body);
  if (data.empty() || data[0].type != 246) return std::nullopt;
  for (auto& p : params(data[0].value)) {
    if (p.type != 128) return p;
  }
  return std::nullopt;
}

class LlrpFaultTest : public LlrpFixture {
 protected:
  /// Starts an ROSpec over all antennas that reports each read as it comes.
  void startReporting(TestClient& c) {
    RoSpecShape shape;
    shape.report = reportSpec(1, 1, kSelectAntennaChannelRssiFirstSeen, false);
    addAndEnable(c, shape);
    EXPECT_EQ(statusCode(request(c, 22, roSpecId(1), 32)), 0);
  }
};

TEST_F(LlrpFaultTest, UnpluggedAntennaIsAnnouncedAndGivesNoReads) {
  for (int i = 0; i < 100; ++i) reader_.push({readOn(1), readOn(2)});
  start();
  auto c = connect();
  ASSERT_TRUE(emu_->setAntennaConnected(1, false));
  auto m = c->receiveType(63);
  ASSERT_TRUE(m);
  auto event = eventOf(*m);
  ASSERT_TRUE(event);
  ASSERT_EQ(event->type, 255);
  EXPECT_EQ(event->value[0], 0);  // disconnected
  EXPECT_EQ(rd16(event->value, 1), 1);
  startReporting(*c);
  for (int i = 0; i < 5; ++i) {
    auto report = c->receiveType(61);
    ASSERT_TRUE(report);
    for (const auto& t : tagReports(*report)) EXPECT_EQ(t.antenna, 2);
  }
  ASSERT_TRUE(emu_->setAntennaConnected(1, true));
  bool seen_plug = false, seen_port1 = false;
  for (int i = 0; i < 50 && !(seen_plug && seen_port1); ++i) {
    auto next = c->receive();
    ASSERT_TRUE(next);
    if (next->type == 63) {
      auto e = eventOf(*next);
      seen_plug = e && e->type == 255 && e->value[0] == 1;
    }
    if (next->type == 61) {
      for (const auto& t : tagReports(*next)) seen_port1 |= t.antenna == 1;
    }
  }
  EXPECT_TRUE(seen_plug);
  EXPECT_TRUE(seen_port1);
  auto missing = emu_->setAntennaConnected(9, false);
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
}

TEST_F(LlrpFaultTest, DroppedConnectionClosesAndTheNextIsAccepted) {
  start();
  auto c = connect();
  ASSERT_TRUE(eventually([&] { return emu_->connected(); }));
  emu_->dropConnection();
  EXPECT_TRUE(c->closedByPeer());
  EXPECT_TRUE(eventually([&] { return !emu_->connected(); }));
  auto again = connect();
  ASSERT_TRUE(again);
  EXPECT_EQ(statusCode(request(*again, 1, Bytes{0}, 11)), 0);
}

TEST_F(LlrpFaultTest, AReaderOffTheNetworkClosesAndTurnsEveryConnectionAway) {
  start();
  auto c = connect();
  ASSERT_TRUE(eventually([&] { return emu_->connected(); }));
  emu_->setPowered(false);
  EXPECT_TRUE(c->closedByPeer());
  auto refused = TestClient::connect(emu_->port());
  ASSERT_TRUE(refused);  // the port accepts, then closes at once, with not a byte sent
  EXPECT_TRUE(refused->closedByPeer());
  EXPECT_FALSE(emu_->connected());
  emu_->setPowered(true);
  auto again = connect();
  ASSERT_TRUE(again);
  EXPECT_EQ(statusCode(request(*again, 1, Bytes{0}, 11)), 0);
}

TEST_F(LlrpFaultTest, TheFaultPlanLetsNCyclesRunThenTheNextStartGoesUnanswered) {
  start();
  auto c = connect();
  RoSpecShape shape;
  shape.report = reportSpec(1, 1, kSelectAntennaChannelRssiFirstSeen, false);
  addAndEnable(*c, shape);
  emu_->planFault(2, false);
  for (int cycle = 0; cycle < 2; ++cycle) {
    EXPECT_EQ(statusCode(request(*c, 22, roSpecId(1), 32)), 0) << "cycle " << cycle;  // START
    EXPECT_EQ(statusCode(request(*c, 23, roSpecId(1), 33)), 0) << "cycle " << cycle;  // STOP
  }
  ASSERT_TRUE(c->send(22, 99, roSpecId(1)));
  EXPECT_TRUE(c->closedByPeer());
  auto refused = TestClient::connect(emu_->port());
  ASSERT_TRUE(refused);
  EXPECT_TRUE(refused->closedByPeer());
}

TEST_F(LlrpFaultTest, SilentReaderReadsRequestsAndSendsNothing) {
  start();
  auto c = connect();
  emu_->setSilent(true);
  ASSERT_TRUE(c->send(1, 1, Bytes{0}));
  EXPECT_TRUE(eventually([&] { return emu_->receivedMessageTypes().size() == 1; }));
  EXPECT_FALSE(c->receive(0.2));  // the answer never comes
  emu_->setSilent(false);
  EXPECT_EQ(statusCode(request(*c, 1, Bytes{0}, 11)), 0);
}

TEST_F(LlrpFaultTest, SlowReportsArriveAfterTheDelay) {
  reader_.push({readOn(3)});
  start();
  auto c = connect();
  emu_->setReportDelay(0.3);
  startReporting(*c);
  const auto t0 = std::chrono::steady_clock::now();
  auto report = c->receiveType(61);
  ASSERT_TRUE(report);
  EXPECT_GE(secondsSince(t0), 0.25);
  EXPECT_EQ(tagReports(*report).size(), 1u);
}

TEST_F(LlrpFaultTest, MalformedReportIsSentOnRequest) {
  start();
  auto c = connect();
  emu_->sendMalformedMessage();
  auto m = c->receiveType(61);
  ASSERT_TRUE(m);
  bool ok = true;
  params(m->body, &ok);
  EXPECT_FALSE(ok);  // the TagReportData claims more bytes than the message holds
  EXPECT_EQ(statusCode(request(*c, 1, Bytes{0}, 11)), 0);  // framing is intact
}

TEST_F(LlrpFaultTest, ReportBufferWarningAndOverflowAreNotified) {
  start();
  auto c = connect();
  emu_->sendReportBufferWarning(90);
  emu_->sendReportBufferOverflow();
  auto warning = c->receiveType(63);
  ASSERT_TRUE(warning);
  auto e = eventOf(*warning);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->type, 250);
  EXPECT_EQ(e->value[0], 90);
  auto overflow = c->receiveType(63);
  ASSERT_TRUE(overflow);
  e = eventOf(*overflow);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->type, 251);
}

TEST_F(LlrpFaultTest, FailingBackingReaderIsAReaderExceptionEvent) {
  reader_.setUnavailable(true);
  start();
  auto c = connect();
  startReporting(*c);
  auto m = c->receiveType(63);
  ASSERT_TRUE(m);
  auto e = eventOf(*m);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->type, 252);
  EXPECT_EQ(state(1), LlrpRoSpecState::kActive);  // the ROSpec keeps running
}

TEST_F(LlrpFaultTest, DestructorTellsTheClientAndCloses) {
  start();
  auto c = connect();
  emu_.reset();
  auto m = c->receiveType(63);
  ASSERT_TRUE(m);
  auto e = eventOf(*m);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->type, 257);  // ConnectionCloseEvent
  EXPECT_TRUE(c->closedByPeer());
}

}  // namespace
}  // namespace rfgrasp::sim::llrp_test
