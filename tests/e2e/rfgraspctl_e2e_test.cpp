// End to end: rfgraspctl against a live daemon, as an operator's script runs it: what it prints
// and its documented exit status (0 done, 1 refused or failed, 2 usage, 3 unreachable, 4 the
// wait timed out); and the daemon's log as a log pipeline reads it (--log-format json).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/e2e/daemon_fixture.hpp"

namespace rfgrasp::e2e {
namespace {

struct CtlRun {
  int status = -1;
  std::string out, err;
};

class RfgraspctlE2eTest : public DaemonE2eTest {
 protected:
  // Runs rfgraspctl with `args` against this test's daemon (or `url`).
  CtlRun ctl(const std::string& args, std::string url = "") const {
    if (url.empty()) url = "http://127.0.0.1:" + std::to_string(daemon_->endpoint().port);
    const auto out = dir_ / "ctl.out", err = dir_ / "ctl.err";
    const std::string cmd = std::string(RFGRASPCTL_PATH) + " --url " + url + " " + args + " >" +
                            out.string() + " 2>" + err.string();
    CtlRun r;
    const int raw = std::system(cmd.c_str());
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    auto slurp = [](const std::filesystem::path& p) {
      std::stringstream ss;
      ss << std::ifstream(p).rdbuf();
      return ss.str();
    };
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }
};

TEST_F(RfgraspctlE2eTest, ExitStatusesSayWhatHappened) {
  const CtlRun done = ctl("inventory --wait --timeout 60");
  EXPECT_EQ(done.status, 0) << done.err;
  EXPECT_EQ(nlohmann::json::parse(done.out)["state"], "succeeded") << done.out;

  // Held behind an e-stop: the wait gives up at its timeout, and the task goes on.
  ASSERT_EQ(ctl("estop --reason test").status, 0);
  const CtlRun held = ctl("inventory --wait --timeout 0.5");
  EXPECT_EQ(held.status, 4) << held.err;
  EXPECT_NE(held.err.find("still queued after 0.5 s"), std::string::npos) << held.err;
  const CtlRun queued = ctl("list --state queued --limit 5");
  EXPECT_EQ(queued.status, 0) << queued.err;
  EXPECT_EQ(nlohmann::json::parse(queued.out)["tasks"].size(), 1u) << queued.out;

  const CtlRun caps = ctl("capabilities");
  EXPECT_EQ(caps.status, 0) << caps.err;
  EXPECT_EQ(nlohmann::json::parse(caps.out)["cell"]["hardware"], "sim") << caps.out;

  const CtlRun refused = ctl("list --state bogus");
  EXPECT_EQ(refused.status, 1);
  EXPECT_NE(refused.err.find("400 state: expected queued"), std::string::npos) << refused.err;
  EXPECT_EQ(ctl("retrieve").status, 2);  // --epc is required
  EXPECT_EQ(ctl("cell", "http://127.0.0.1:1").status, 3);
}

class JsonLogE2eTest : public DaemonE2eTest {
 protected:
  CellOptions cellOptions() const override {
    CellOptions o;
    o.daemon_args = {"--log-format", "json", "--log-level", "info"};
    return o;
  }
};

// A log pipeline reads one JSON object per line, whatever the messages hold.
TEST_F(JsonLogE2eTest, EveryLogLineIsAJsonRecord) {
  const std::string id = daemon_->submit({{"kind", "inventory"}});
  ASSERT_FALSE(id.empty());
  daemon_->waitTask(id, 60, finished);
  std::istringstream lines(daemon_->log());
  std::string line;
  int records = 0;
  bool started = false;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    ASSERT_TRUE(j.is_object()) << "not JSON: " << line;
    EXPECT_TRUE(j.contains("ts") && j.contains("level") && j.contains("msg")) << line;
    started |= j.value("msg", "").find("task " + id + " (inventory) started") != std::string::npos;
    ++records;
  }
  EXPECT_GT(records, 3);
  EXPECT_TRUE(started) << daemon_->log();
}

}  // namespace
}  // namespace rfgrasp::e2e
