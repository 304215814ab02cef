#include "drivers/ur/rtde_protocol.hpp"

#include <gtest/gtest.h>

#include "drivers/ur/control_program.hpp"

namespace rfgrasp::drivers::ur::rtde {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes bytesOf(std::string_view s) { return Bytes(s.begin(), s.end()); }

TEST(RtdeProtocolTest, RequestsAreFramedBigEndian) {
  // size 5 (header included), 'V', version 2.
  EXPECT_EQ(frame(Type::kRequestProtocolVersion, protocolVersionRequest(2)),
            (Bytes{0x00, 0x05, 'V', 0x00, 0x02}));
  // 500.0 Hz is 0x407F400000000000 as an IEEE double, then the names.
  Bytes want = {0x40, 0x7F, 0x40, 0, 0, 0, 0, 0};
  const Bytes names = bytesOf("timestamp,actual_q");
  want.insert(want.end(), names.begin(), names.end());
  EXPECT_EQ(setupOutputsRequest(500.0, {"timestamp", "actual_q"}), want);
  EXPECT_EQ(setupInputsRequest({"input_int_register_24"}), bytesOf("input_int_register_24"));
}

TEST(RtdeProtocolTest, SetupRepliesBecomeRecipesOrNameWhatWasRefused) {
  Bytes reply = {3};
  const Bytes types = bytesOf("DOUBLE,VECTOR6D,INT32");
  reply.insert(reply.end(), types.begin(), types.end());
  auto r = decodeSetupReply(reply, {"timestamp", "actual_q", "robot_mode"}, "outputs");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->id, 3);
  EXPECT_EQ(r->types, (std::vector{FieldType::kDouble, FieldType::kVector6d, FieldType::kInt32}));
  EXPECT_EQ(r->payloadBytes(), 1u + 8 + 48 + 4);
  EXPECT_EQ(r->index("robot_mode"), 2u);

  Bytes refused = {0};
  const Bytes t2 = bytesOf("IN_USE,NOT_FOUND");
  refused.insert(refused.end(), t2.begin(), t2.end());
  auto bad = decodeSetupReply(refused, {"input_int_register_24", "input_banana"}, "inputs");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message,
            "the controller refused the RTDE inputs: input_int_register_24 (held by another RTDE "
            "client), input_banana (not a field of this controller)");
  auto count = decodeSetupReply(reply, {"timestamp"}, "outputs");
  ASSERT_FALSE(count);
  EXPECT_EQ(count.error().message,
            "RTDE reply to outputs setup lists 3 types for 1 fields: 'DOUBLE,VECTOR6D,INT32'");
}

TEST(RtdeProtocolTest, DataPackagesRoundTripAndWrongSizesAreErrors) {
  Recipe recipe{7, {"a", "b", "c"}, {FieldType::kInt32, FieldType::kDouble, FieldType::kUint32}};
  const std::vector<Value> values = {Value(std::int32_t{-2}), Value(1.5), Value(std::uint32_t{9})};
  auto payload = dataPackage(recipe, values);
  ASSERT_TRUE(payload);
  EXPECT_EQ(*payload, (Bytes{7, 0xFF, 0xFF, 0xFF, 0xFE, 0x3F, 0xF8, 0, 0, 0, 0, 0, 0, 0, 0, 0, 9}));
  auto back = decodeDataPackage(*payload, recipe);
  ASSERT_TRUE(back);
  EXPECT_EQ(std::get<std::int32_t>((*back)[0]), -2);
  EXPECT_EQ(std::get<double>((*back)[1]), 1.5);
  EXPECT_EQ(std::get<std::uint32_t>((*back)[2]), 9u);

  Bytes truncated(payload->begin(), payload->end() - 1);
  auto short_one = decodeDataPackage(truncated, recipe);
  ASSERT_FALSE(short_one);
  EXPECT_EQ(short_one.error().message, "RTDE data package has 16 bytes, recipe 7 needs 17");
  (*payload)[0] = 8;
  EXPECT_EQ(decodeDataPackage(*payload, recipe).error().message,
            "RTDE data package of recipe 8, expected 7");
  const std::vector<Value> wrong = {Value(1.0), Value(1.5), Value(std::uint32_t{9})};
  EXPECT_EQ(dataPackage(recipe, wrong).error().message, "RTDE input field 'a' has the wrong type");
}

TEST(RtdeProtocolTest, FramerCutsAStreamAndRefusesBrokenHeaders) {
  Framer f;
  Bytes stream = frame(Type::kStart, Bytes{1});
  const Bytes second = frame(Type::kPause, Bytes{0});
  stream.insert(stream.end(), second.begin(), second.end());
  f.append(std::span(stream.data(), 2));
  EXPECT_FALSE(*f.next());  // half a header
  f.append(std::span(stream.data() + 2, stream.size() - 2));
  auto p = f.next();
  ASSERT_TRUE(p && *p);
  EXPECT_EQ((*p)->type, 'S');
  EXPECT_EQ((*p)->payload, Bytes{1});
  p = f.next();
  ASSERT_TRUE(p && *p);
  EXPECT_EQ((*p)->type, 'P');
  EXPECT_FALSE(*f.next());

  Framer tiny;
  tiny.append(Bytes{0x00, 0x02, 'U'});
  EXPECT_EQ(tiny.next().error().message,
            "RTDE packet header says 2 bytes, less than the header itself");
  Framer unknown;
  unknown.append(Bytes{0x00, 0x03, 'Z'});
  EXPECT_EQ(unknown.next().error().message, "RTDE packet of unknown type 90 (3 bytes)");
}

TEST(RtdeProtocolTest, TextMessagesAndVersionsDecodeWithTheirSizesChecked) {
  Bytes m = {5};
  for (char c : std::string("hello")) m.push_back(static_cast<std::uint8_t>(c));
  m.push_back(3);
  for (char c : std::string("PRG")) m.push_back(static_cast<std::uint8_t>(c));
  m.push_back(1);
  auto text = decodeTextMessage(m);
  ASSERT_TRUE(text) << text.error().message;
  EXPECT_EQ(text->message, "hello");
  EXPECT_EQ(text->source, "PRG");
  EXPECT_EQ(text->level, TextMessage::Level::kError);
  Bytes cut(m.begin(), m.begin() + 3);
  EXPECT_EQ(decodeTextMessage(cut).error().message,
            "RTDE text message's message says 5 bytes, 2 are left");
  m.back() = 9;
  EXPECT_EQ(decodeTextMessage(m).error().message, "RTDE text message level 9 is not 0..3");

  const Bytes v = {0, 0, 0, 5, 0, 0, 0, 11, 0, 0, 0, 1, 0, 1, 0x9A, 0x1C};
  auto version = decodeControllerVersion(v);
  ASSERT_TRUE(version);
  EXPECT_EQ(version->major, 5u);
  EXPECT_EQ(version->minor, 11u);
  EXPECT_EQ(version->build, 0x19A1Cu);
  EXPECT_FALSE(decodeControllerVersion(Bytes{0, 0, 0, 5}));
  EXPECT_EQ(decodeAccepted(Bytes{}, "start").error().message,
            "RTDE reply to start has 0 bytes, expected 1");
}

TEST(ControlProgramTest, ReadsTheDocumentedRegistersAndStopsOnAStaleHeartbeat) {
  ControlProgramOptions o;
  o.watchdog_cycles = 25;
  const std::string p = controlProgram(o);
  EXPECT_TRUE(p.starts_with("def rfgrasp_control():\n"));
  EXPECT_TRUE(p.ends_with("end\n"));
  EXPECT_NE(p.find("beat = read_input_integer_register(24)"), std::string::npos);
  EXPECT_NE(p.find("mode = read_input_integer_register(25)"), std::string::npos);
  EXPECT_NE(p.find("read_input_float_register(24), read_input_float_register(25)"),
            std::string::npos);
  EXPECT_NE(p.find("read_input_float_register(29)]"), std::string::npos);
  EXPECT_NE(p.find("if missed > 25:"), std::string::npos);
  EXPECT_NE(p.find("servoj(q, 0, 0, 0.002, 0.1, 300)"), std::string::npos);
  EXPECT_NE(p.find("stopj(3)"), std::string::npos);
  EXPECT_NE(p.find("write_output_integer_register(24, -1)"), std::string::npos);
}

}  // namespace
}  // namespace rfgrasp::drivers::ur::rtde
