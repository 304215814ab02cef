// The RTDE interface over a raw socket: handshake, recipes, data both ways, hostile packages.

#include <random>

#include "sim/ur_emulator/test/test_support.hpp"

namespace rfgrasp::sim::test {
namespace {

std::string types(const RtdePacket& reply) { return reply.payload.substr(1); }
int recipeId(const RtdePacket& reply) { return static_cast<std::uint8_t>(reply.payload[0]); }

using UrEmulatorRtdeTest = EmulatorTest;

TEST_F(UrEmulatorRtdeTest, NegotiatesVersion2AndReportsAnESeriesController) {
  RtdeClient c(emu().rtdePort());
  ASSERT_TRUE(c.connected());
  auto v1 = c.request('V', be16(1));
  ASSERT_TRUE(v1);
  EXPECT_EQ(v1->payload, std::string(1, '\0'));  // only protocol 2 is emulated
  EXPECT_TRUE(c.negotiate());
  auto version = c.request('v', "");
  ASSERT_TRUE(version);
  ASSERT_EQ(version->payload.size(), 16u);
  EXPECT_EQ(readBe32(version->payload, 0), 5u);
  EXPECT_GE(readBe32(version->payload, 4), 0u);
}

TEST_F(UrEmulatorRtdeTest, OutputSetupAnswersTypesAndRefusesUnknownNames) {
  RtdeClient c(emu().rtdePort());
  ASSERT_TRUE(c.negotiate());
  auto ok = c.setupOutputs(125.0,
                           "timestamp,actual_q,robot_mode,joint_mode,safety_status_bits,"
                           "runtime_state,speed_scaling,output_int_register_24,"
                           "input_double_register_3,output_bit_register_64");
  ASSERT_TRUE(ok);
  EXPECT_EQ(recipeId(*ok), 1);
  EXPECT_EQ(types(*ok),
            "DOUBLE,VECTOR6D,INT32,VECTOR6INT32,UINT32,UINT32,DOUBLE,INT32,DOUBLE,BOOL");
  auto unknown = c.setupOutputs(125.0, "timestamp,no_such_field,output_int_register_48");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(recipeId(*unknown), 0);
  EXPECT_EQ(types(*unknown), "DOUBLE,NOT_FOUND,NOT_FOUND");
  auto too_fast = c.setupOutputs(501.0, "timestamp");
  ASSERT_TRUE(too_fast);
  EXPECT_EQ(recipeId(*too_fast), 0);
  auto zero = c.setupOutputs(0.0, "timestamp");
  ASSERT_TRUE(zero);
  EXPECT_EQ(recipeId(*zero), 0);
}

TEST_F(UrEmulatorRtdeTest, InputSetupRefusesRegistersAnotherClientOwns) {
  RtdeClient a(emu().rtdePort()), b(emu().rtdePort());
  ASSERT_TRUE(a.negotiate());
  ASSERT_TRUE(b.negotiate());
  auto mine = a.setupInputs("input_int_register_24,input_double_register_24");
  ASSERT_TRUE(mine);
  EXPECT_EQ(recipeId(*mine), 1);
  EXPECT_EQ(types(*mine), "INT32,DOUBLE");
  auto theirs = b.setupInputs("input_int_register_25,input_int_register_24");
  ASSERT_TRUE(theirs);
  EXPECT_EQ(recipeId(*theirs), 0);
  EXPECT_EQ(types(*theirs), "INT32,IN_USE");
  auto missing = b.setupInputs("input_int_register_25,actual_q");
  ASSERT_TRUE(missing);
  EXPECT_EQ(recipeId(*missing), 0);
  EXPECT_EQ(types(*missing), "INT32,NOT_FOUND");
  auto free = b.setupInputs("input_int_register_25");
  ASSERT_TRUE(free);
  EXPECT_EQ(recipeId(*free), 1);
}

TEST_F(UrEmulatorRtdeTest, DataPackagesComeAtTheRequestedRateInControllerTime) {
  RtdeClient c(emu().rtdePort());
  ASSERT_TRUE(c.negotiate());
  ASSERT_TRUE(c.setupOutputs(125.0, "timestamp,actual_q,robot_mode,safety_mode"));
  ASSERT_TRUE(c.start());
  std::vector<double> stamps;
  while (stamps.size() < 30) {
    auto p = c.receiveType('U');
    ASSERT_TRUE(p);
    ASSERT_EQ(p->payload.size(), 1u + 8 + 48 + 4 + 4);
    EXPECT_EQ(p->payload[0], '\1');
    stamps.push_back(readBeF64(p->payload, 1));
    const JointVector q0 = testStartQ();
    EXPECT_NEAR(readBeF64(p->payload, 9), q0[0], 1e-9);
    EXPECT_EQ(readBe32(p->payload, 57), 7u);  // RUNNING
    EXPECT_EQ(readBe32(p->payload, 61), 1u);  // NORMAL
  }
  for (std::size_t i = 1; i < stamps.size(); ++i) {
    EXPECT_NEAR(stamps[i] - stamps[i - 1], 0.008, 1e-9);
  }
  auto paused = c.request('P', "");
  ASSERT_TRUE(paused);
  EXPECT_EQ(paused->payload, std::string(1, '\1'));
}

TEST_F(UrEmulatorRtdeTest, InputsReachTheProgramAndItsOutputsComeBack) {
  RtdeClient c(emu().rtdePort());
  ASSERT_TRUE(c.negotiate());
  ASSERT_TRUE(c.setupOutputs(500.0, "output_int_register_0,output_double_register_0"));
  auto in = c.setupInputs("input_int_register_0,input_double_register_1");
  ASSERT_TRUE(in);
  ASSERT_EQ(recipeId(*in), 1);
  ASSERT_TRUE(c.start());
  sendScript(
      "def echo():\n"
      "  while True:\n"
      "    write_output_integer_register(0, read_input_integer_register(0) + 1)\n"
      "    write_output_float_register(0, read_input_float_register(1) * 2)\n"
      "    sync()\n"
      "  end\n"
      "end\n");
  ASSERT_TRUE(c.send('U', std::string(1, '\1') + be32(41) + beF64(1.25)));
  bool seen = false;
  for (int i = 0; i < 2000 && !seen; ++i) {
    auto p = c.receiveType('U');
    ASSERT_TRUE(p);
    seen = readBe32(p->payload, 1) == 42u && readBeF64(p->payload, 5) == 2.5;
  }
  EXPECT_TRUE(seen);
  EXPECT_EQ(emu().controllerState().registers.input_int[0], 41);
}

TEST_F(UrEmulatorRtdeTest, MalformedClientPackagesAreReportedNotFatal) {
  RtdeClient c(emu().rtdePort());
  ASSERT_TRUE(c.negotiate());
  ASSERT_TRUE(c.setupOutputs(10.0, "timestamp"));
  ASSERT_TRUE(c.setupInputs("input_int_register_0"));
  ASSERT_TRUE(c.start());
  ASSERT_TRUE(c.send('U', std::string(1, '\1') + be16(7)));    // wrong size for recipe
  ASSERT_TRUE(c.send('U', std::string(1, '\x09') + be32(7)));  // unknown recipe id
  ASSERT_TRUE(c.send('Z', "what"));                            // unknown type
  ASSERT_TRUE(c.send('U', ""));                                // no recipe id
  ASSERT_TRUE(waitFor([&] {
    (void)c.receive(0.05);
    return c.messages().size() >= 4;
  }));
  EXPECT_NE(c.messages()[0].find("needs 4"), std::string::npos) << c.messages()[0];
  EXPECT_NE(c.messages()[1].find("never set up"), std::string::npos) << c.messages()[1];
  EXPECT_NE(c.messages()[2].find("unknown"), std::string::npos) << c.messages()[2];
  // The session still works.
  EXPECT_TRUE(c.receiveType('U'));
  // A size smaller than the header breaks the framing: the controller hangs up.
  ASSERT_TRUE(c.raw().sendBytes(std::string("\x00\x01\x55", 3)));
  EXPECT_TRUE(c.raw().waitClosed(5.0));
  // Random bytes from many clients never take the emulator down.
  std::mt19937 rng(7);
  for (int k = 0; k < 20; ++k) {
    RtdeClient junk(emu().rtdePort());
    std::string bytes;
    for (int i = 0; i < 2000; ++i) bytes.push_back(static_cast<char>(rng() & 0xff));
    (void)junk.raw().sendBytes(bytes);
  }
  RtdeClient after(emu().rtdePort());
  EXPECT_TRUE(after.negotiate());
}

TEST_F(UrEmulatorRtdeTest, InjectedMalformedPackagesReachTheClient) {
  RtdeClient c(emu().rtdePort());
  ASSERT_TRUE(c.negotiate());
  ASSERT_TRUE(c.setupOutputs(10.0, "timestamp,actual_q"));
  ASSERT_TRUE(c.start());
  ASSERT_TRUE(c.receiveType('U'));
  emu().sendMalformedRtde(MalformedRtde::kUnknownType);
  ASSERT_TRUE(c.receiveType('X'));
  emu().sendMalformedRtde(MalformedRtde::kTruncatedData);
  bool truncated = false;
  for (int i = 0; i < 50 && !truncated; ++i) {
    auto p = c.receiveType('U');
    ASSERT_TRUE(p);
    truncated = p->payload.size() < 1u + 8 + 48;
  }
  EXPECT_TRUE(truncated);
  emu().sendMalformedRtde(MalformedRtde::kBadSize);
  ASSERT_TRUE(c.raw().fill(3, 5.0));
  bool bad = false;
  for (int i = 0; i < 200 && !bad; ++i) {
    if (readBe16(c.raw().buffer(), 0) < 3) {
      bad = true;
    } else {
      ASSERT_TRUE(c.receive());
      ASSERT_TRUE(c.raw().fill(3, 5.0));
    }
  }
  EXPECT_TRUE(bad);
}

TEST_F(UrEmulatorRtdeTest, SilenceSlownessAndFloods) {
  RtdeClient c(emu().rtdePort());
  ASSERT_TRUE(c.negotiate());
  ASSERT_TRUE(c.setupOutputs(100.0, "timestamp"));
  ASSERT_TRUE(c.start());
  ASSERT_TRUE(c.receiveType('U'));
  emu().setSilent(true);
  // Drain what was already queued, then nothing comes for a while.
  while (c.receive(0.2)) {
  }
  EXPECT_FALSE(c.receive(0.3));
  EXPECT_EQ(emu().rtdeClientCount(), 1);
  emu().setSilent(false);
  auto resumed = c.receiveType('U');
  ASSERT_TRUE(resumed);
  // A slow controller: the reply comes 2 controller seconds late.
  emu().setReplyDelay(2.0);
  const double asked_s = emu().controllerTime_s();
  auto version = c.request('v', "", 10.0);
  ASSERT_TRUE(version);
  EXPECT_GE(emu().controllerTime_s() - asked_s, 1.9);
  emu().setReplyDelay(0.0);
  emu().floodTextMessages(500);
  ASSERT_TRUE(waitFor([&] {
    (void)c.receive(0.05);
    return c.messages().size() >= 500;
  }));
}

}  // namespace
}  // namespace rfgrasp::sim::test
