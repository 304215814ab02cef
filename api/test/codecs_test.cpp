#include "api/codecs.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace rfgrasp::api {
namespace {

TEST(CodecsTest, ParsesARetrieveRequest) {
  auto s = parseTaskRequest(
      R"({"kind": "retrieve", "epc": "3034257bf7194e4000000001", "bin": "bin-a", "priority": 3})");
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->kind, engine::TaskKind::kRetrieve);
  EXPECT_EQ(s->epc_hex, "3034257BF7194E4000000001");  // normalised to upper case
  EXPECT_EQ(s->bin, "bin-a");
  EXPECT_EQ(s->priority, 3);
}

TEST(CodecsTest, BadRequestsNameTheField) {
  EXPECT_EQ(parseTaskRequest("{").error().message, "the body is not valid JSON");
  EXPECT_EQ(parseTaskRequest("[]").error().message, "the body must be a JSON object");
  EXPECT_EQ(parseTaskRequest(R"({"epc": "x"})").error().message,
            "kind: required, one of \"retrieve\", \"sort\", \"inventory\"");
  EXPECT_EQ(parseTaskRequest(R"({"kind": "fetch"})").error().message,
            "kind: expected \"retrieve\", \"sort\" or \"inventory\", got \"fetch\"");
  EXPECT_NE(parseTaskRequest(R"({"kind": "retrieve", "epc": "12"})")
                .error()
                .message.find("epc: expected 24 hexadecimal digits"),
            std::string::npos);
  EXPECT_NE(parseTaskRequest(R"({"kind": "inventory", "colour": "red"})")
                .error()
                .message.find("colour: unknown field"),
            std::string::npos);
  EXPECT_EQ(parseTaskRequest(R"({"kind": "retrieve", "epc": "3034257BF7194E4000000001",
                                 "place_position": [1, 2]})")
                .error()
                .message,
            "place_position: expected [x, y, z] in metres");
  EXPECT_EQ(parseTaskRequest(R"({"kind": "sort", "class": 7})").error().message,
            "class: expected a string");
}

TEST(CodecsTest, ReportRoundTrips) {
  engine::TaskReport r;
  r.traveled_m = 1.5;
  r.until_grasp.exploring_m = 0.5;
  r.until_grasp.home_m = 0.75;
  r.grasp_attempts = 3;
  r.phases.push_back({engine::Phase::kGrasping, 1.0, 2.0});
  r.items.push_back({"3034257BF7194E4000000001", true, 2, ""});
  engine::InventoryEntry e;
  e.epc_hex = "3034257BF7194E4000000001";
  e.p_W = geometry::Vec3(0.5, 0.1, 0.02);
  e.Sigma_p = geometry::Mat3::Identity() * 1e-4;
  e.read_count = 40;
  r.inventory.push_back(e);
  auto back = taskReportFromJson(toJson(r));
  ASSERT_TRUE(back);
  EXPECT_DOUBLE_EQ(back->traveled_m, 1.5);
  EXPECT_DOUBLE_EQ(back->until_grasp.exploring_m, 0.5);
  EXPECT_DOUBLE_EQ(back->until_grasp.home_m, 0.75);
  EXPECT_DOUBLE_EQ(back->until_grasp.set_aside_m, 0.0);
  EXPECT_EQ(back->phases[0].phase, engine::Phase::kGrasping);
  EXPECT_TRUE(back->items[0].placed);
  EXPECT_TRUE(back->inventory[0].p_W.isApprox(e.p_W));
  EXPECT_DOUBLE_EQ(back->inventory[0].Sigma_p(1, 1), 1e-4);
}

TEST(CodecsTest, AStoredReportOfTheWrongShapeIsAnErrorNotARead) {
  // Found by fuzz_codecs: a covariance row of two numbers was read past its end.
  const auto j = nlohmann::json::parse(
      R"({"inventory": [{"epc": "A", "position": [1, 2, 3], "covariance": [[1, 0, 0], [0, 1],
           [0, 0, 1]], "read_count": 3, "last_seen_s": 1}]})");
  auto r = taskReportFromJson(j);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kParse);
  EXPECT_NE(r.error().message.find("stored task report is malformed"), std::string::npos);
  const auto short_position = nlohmann::json::parse(
      R"({"inventory": [{"epc": "A", "position": [1], "covariance": [], "read_count": 3,
           "last_seen_s": 1}]})");
  EXPECT_FALSE(taskReportFromJson(short_position));
  // Found by fuzz_codecs (UBSan): a count past int was converted with undefined behaviour.
  for (const char* count : {"22222222222222222222", "4294967296", "1.5", "-3000000000"}) {
    const auto big = nlohmann::json::parse(std::string(R"({"grasp_attempts": )") + count + "}");
    auto bad = taskReportFromJson(big);
    ASSERT_FALSE(bad) << count;
    EXPECT_NE(bad.error().message.find("expected an integer in the range of int"),
              std::string::npos)
        << bad.error().message;
  }
}

TEST(CodecsTest, ProblemDocumentsAndStatuses) {
  const auto j = nlohmann::json::parse(problemJson(422, "Unprocessable Content", "epc: bad"));
  EXPECT_EQ(j["status"], 422);
  EXPECT_EQ(j["detail"], "epc: bad");
  EXPECT_EQ(httpStatus(ErrorCode::kNotFound), 404);
  EXPECT_EQ(httpStatus(ErrorCode::kFailedPrecondition), 409);
  EXPECT_EQ(httpStatus(ErrorCode::kUnavailable), 503);
  EXPECT_EQ(nowRfc3339().size(), 24u);
}

}  // namespace
}  // namespace rfgrasp::api
