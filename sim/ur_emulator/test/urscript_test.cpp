// The URScript subset on its own: compiler and interpreter with a scripted builtin table.

#include <gtest/gtest.h>

#include <map>
#include <random>

#include "sim/ur_emulator/urscript_interpreter.hpp"
#include "sim/ur_emulator/urscript_lexer.hpp"
#include "sim/ur_emulator/urscript_parser.hpp"

namespace rfgrasp::sim::urscript {
namespace {

using Kind = ScriptError::Kind;

/// Registers and a cycle counter standing in for the controller.
class Harness {
 public:
  Harness() {
    addPureBuiltins(table_);
    table_.add("read_input_integer_register",
               {1, 1, false, [this](std::vector<Value>& a, int) -> ScriptExpected<Value> {
                  return Value(inputs_[a[0].asInt()]);
                }});
    table_.add("write_output_integer_register",
               {2, 2, false, [this](std::vector<Value>& a, int line) -> ScriptExpected<Value> {
                  auto v = intArg(a, 1, "write_output_integer_register", line);
                  if (!v) return std::unexpected(v.error());
                  outputs_[a[0].asInt()] = *v;
                  return Value();
                }});
    table_.add("sync", {0, 0, true, [this](std::vector<Value>&, int line) -> ScriptExpected<Value> {
                          // A controller that ends a program sooner or later (random scripts).
                          if (cycles_ >= 1000000) {
                            return scriptFail(Kind::kAborted, line, "stopped by the test");
                          }
                          ++cycles_;
                          inputs_[1] = cycles_;  // an input that changes with time
                          return Value();
                        }});
    table_.add("textmsg", {1, 2, false, [this](std::vector<Value>& a, int) {
                             log_.push_back(format(a[0]) + (a.size() > 1 ? format(a[1]) : ""));
                             return ScriptExpected<Value>(Value());
                           }});
  }

  /// Compiles and runs; the outcome or the error.
  ScriptExpected<Interpreter::Outcome> run(const std::string& source) {
    auto program = compile(source, table_);
    if (!program) return std::unexpected(program.error());
    program_ = std::make_unique<Program>(std::move(*program));
    interpreter_ = std::make_unique<Interpreter>(*program_, table_);
    return interpreter_->run();
  }
  const Value& global(const std::string& name) { return interpreter_->globals().at(name); }

  BuiltinTable table_;
  std::map<int, std::int32_t> inputs_;
  std::map<int, std::int32_t> outputs_;
  std::vector<std::string> log_;
  int cycles_ = 0;
  std::unique_ptr<Program> program_;
  std::unique_ptr<Interpreter> interpreter_;
};

TEST(UrEmulatorScriptTest, ArithmeticHasExactAnswers) {
  Harness h;
  auto r = h.run(R"(def p():
  a = 7 + 3 * 2
  b = (7 + 3) * 2
  c = 7 % 3
  d = 7 / 2
  e = -2 * -3
  f = 1e-3 * 1000
  g = 2147483647 + 1
  h = [1, 2.5, 3][1]
  i = not (1 > 2) and 3 >= 3
  j = 1 == 1.0
  k = "a" != "b"
  l = 10 - 4 - 3
  m = 2.5e2 + .5
  n = floor(-2.5) + abs(-3) + sqrt(16)
  o = norm([3, 4])
end
)");
  ASSERT_TRUE(r) << r.error().describe();
  EXPECT_EQ(h.global("a").asInt(), 13);
  EXPECT_EQ(h.global("b").asInt(), 20);
  EXPECT_EQ(h.global("c").asInt(), 1);
  EXPECT_DOUBLE_EQ(h.global("d").asNumber(), 3.5);
  EXPECT_EQ(h.global("e").asInt(), 6);
  EXPECT_DOUBLE_EQ(h.global("f").asNumber(), 1.0);
  EXPECT_EQ(h.global("g").asInt(), INT32_MIN);  // wraps at 32 bits
  EXPECT_DOUBLE_EQ(h.global("h").asNumber(), 2.5);
  EXPECT_TRUE(h.global("i").asBool());
  EXPECT_TRUE(h.global("j").asBool());
  EXPECT_TRUE(h.global("k").asBool());
  EXPECT_EQ(h.global("l").asInt(), 3);
  EXPECT_DOUBLE_EQ(h.global("m").asNumber(), 250.5);
  EXPECT_DOUBLE_EQ(h.global("n").asNumber(), -3 + 3 + 4.0);
  EXPECT_DOUBLE_EQ(h.global("o").asNumber(), 5.0);
}

TEST(UrEmulatorScriptTest, ControlFlowFunctionsAndScopes) {
  Harness h;
  auto r = h.run(R"(def p():
  # loops, branches, nested defs with return, recursion, globals
  def fact(n):
    if n <= 1:
      return 1
    end
    return n * fact(n - 1)
  end
  def bump():
    global counter
    counter = counter + 1
    shadow = 99
  end
  counter = 0
  shadow = 1
  total = 0
  i = 0
  while i < 10:
    i = i + 1
    if i % 2 == 0:
      continue
    elif i == 9:
      break
    else:
      total = total + i
    end
    bump()
  end
  l = [0, 0, 0]
  l[1] = fact(5)
  grade = "none"
  if total > 100:
    grade = "high"
  elif total > 10:
    grade = "mid"
  else:
    grade = "low"
  end
end
)");
  ASSERT_TRUE(r) << r.error().describe();
  EXPECT_EQ(h.global("total").asInt(), 1 + 3 + 5 + 7);
  EXPECT_EQ(h.global("counter").asInt(), 4);
  EXPECT_EQ(h.global("shadow").asInt(), 1);  // bump()'s shadow was local
  EXPECT_EQ(h.global("i").asInt(), 9);
  EXPECT_EQ(h.global("l").asList()[1].asInt(), 120);
  EXPECT_EQ(h.global("grade").asString(), "mid");
}

TEST(UrEmulatorScriptTest, RegistersAndTime) {
  Harness h;
  h.inputs_[24] = 7;
  auto r = h.run(R"(def p():
  v = read_input_integer_register(24)
  write_output_integer_register(3, v * 6)
  n = 0
  while n < 30000:
    n = n + 1
    sync()
  end
  textmsg("done ", n)
  halt
  write_output_integer_register(4, 1)
end
)");
  ASSERT_TRUE(r) << r.error().describe();
  EXPECT_EQ(*r, Interpreter::Outcome::kHalted);
  EXPECT_EQ(h.outputs_[3], 42);
  EXPECT_FALSE(h.outputs_.contains(4));
  EXPECT_EQ(h.cycles_, 30000);  // a loop that uses time is no infinite loop
  ASSERT_EQ(h.log_.size(), 1u);
  EXPECT_EQ(h.log_[0], "done 30000");
}

TEST(UrEmulatorScriptTest, HaltInANestedFunctionEndsTheProgram) {
  Harness h;
  auto r = h.run("def p():\n  def stop():\n    halt\n  end\n  x = 1\n  stop()\n  x = 2\nend\n");
  ASSERT_TRUE(r) << r.error().describe();
  EXPECT_EQ(*r, Interpreter::Outcome::kHalted);
  EXPECT_EQ(h.global("x").asInt(), 1);
}

TEST(UrEmulatorScriptTest, BareStatementsAreAnUnnamedProgram) {
  Harness h;
  auto r = h.run("write_output_integer_register(0, 5)\n");
  ASSERT_TRUE(r) << r.error().describe();
  EXPECT_EQ(h.outputs_[0], 5);
  EXPECT_EQ(h.program_->name, "<unnamed>");
}

struct ErrorCase {
  const char* source;
  Kind kind;
  int line;
  const char* says;
};

class UrEmulatorScriptErrorTest : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(UrEmulatorScriptErrorTest, NamesTheLine) {
  Harness h;
  auto r = h.run(GetParam().source);
  ASSERT_FALSE(r) << GetParam().source;
  EXPECT_EQ(r.error().kind, GetParam().kind) << r.error().describe();
  EXPECT_EQ(r.error().line, GetParam().line) << r.error().describe();
  EXPECT_NE(r.error().describe().find(GetParam().says), std::string::npos) << r.error().describe();
  EXPECT_NE(r.error().describe().find("line " + std::to_string(GetParam().line)),
            std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    Errors, UrEmulatorScriptErrorTest,
    ::testing::Values(
        ErrorCase{"def p():\n  x = 1\n  y = = 2\nend\n", Kind::kCompile, 3, "syntax error"},
        ErrorCase{"def p():\n  x = 1\n\n  movel(x)\nend\n", Kind::kCompile, 4,
                  "unknown function 'movel'"},
        ErrorCase{"def p():\n  sync(1)\nend\n", Kind::kCompile, 2, "takes 0 arguments"},
        ErrorCase{"def p():\n  x = 1\n", Kind::kCompile, 1, "no matching end"},
        ErrorCase{"def p():\n  s = \"open\nend\n", Kind::kCompile, 2, "unterminated string"},
        ErrorCase{"def p():\n  x = 1 $ 2\nend\n", Kind::kCompile, 2, "unexpected character"},
        ErrorCase{"def p():\n  thread t():\n  end\nend\n", Kind::kCompile, 2, "outside"},
        ErrorCase{"def p():\nend\ndef q():\nend\n", Kind::kCompile, 3, "one outermost def"},
        ErrorCase{"def p():\n  x = 99999999999\nend\n", Kind::kCompile, 2, "32 bits"},
        ErrorCase{"def p():\n  x = 1\n  y = x + \"a\"\nend\n", Kind::kRuntime, 3, "cannot combine"},
        ErrorCase{"def p():\n  l = [1, 2]\n  x = l[2]\nend\n", Kind::kRuntime, 3, "out of range"},
        ErrorCase{"def p():\n  x = 1\n  y = z\nend\n", Kind::kRuntime, 3, "'z' is not defined"},
        ErrorCase{"def p():\n  x = 1 / 0\nend\n", Kind::kRuntime, 2, "division by zero"},
        ErrorCase{"def p():\n  if 1:\n  end\nend\n", Kind::kRuntime, 2, "not a bool"},
        ErrorCase{"def p():\n  write_output_integer_register(1, 0.5)\nend\n", Kind::kRuntime, 2,
                  "must be an int"},
        ErrorCase{"def p():\n  def f():\n    return f()\n  end\n  f()\nend\n", Kind::kRuntime, 3,
                  "nested deeper"},
        ErrorCase{"def p():\n  x = 0\n  while True:\n    x = x + 1\n  end\nend\n", Kind::kRuntime,
                  4, "infinite loop detected"}));

TEST(UrEmulatorScriptTest, AnEmptyLoopWithoutTimeIsAnInfiniteLoopToo) {
  Harness h;
  auto r = h.run("def p():\n  while True:\n  end\nend\n");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().line, 2);
  EXPECT_NE(r.error().message.find("infinite loop"), std::string::npos);
}

TEST(UrEmulatorScriptTest, HostileSourceIsRefusedWithoutACrash) {
  Harness h;
  EXPECT_FALSE(h.run("def p():\n  x = " + std::string(20000, '(') + "1\nend\n"));
  EXPECT_FALSE(h.run(std::string("\x00\xff\x01garbage", 10)));
  EXPECT_FALSE(h.run("def p():\n" + std::string(5000, '[')));
  std::string deep = "def p():\n";
  for (int i = 0; i < 300; ++i) deep += "if True:\n";
  EXPECT_FALSE(h.run(deep));
  EXPECT_TRUE(h.run(""));  // an empty script runs, and ends at once
}

TEST(UrEmulatorScriptTest, RandomTokenSoupNeverCrashes) {
  static const std::vector<std::string> kPieces = {
      "def ",   "p",       "(",      ")",     ":", "\n",   "end",   "if ",   "elif ",   "else",
      "while ", "True",    "x",      " = ",   "1", "2.5",  "\"s\"", "[",     "]",       ",",
      "+",      "-",       "*",      "/",     "%", "==",   "not ",  " and ", "return ", "halt",
      "sync()", "global ", "local ", "break", "#", "abs(", "q[0]"};
  std::mt19937 rng(3);
  for (int i = 0; i < 3000; ++i) {
    std::string src;
    const int n = 1 + static_cast<int>(rng() % 60);
    for (int k = 0; k < n; ++k) src += kPieces[rng() % kPieces.size()];
    Harness h;
    (void)h.run(src);  // any outcome but a crash
  }
}

TEST(UrEmulatorScriptTest, BlockDepthFollowsDefAndEnd) {
  EXPECT_EQ(blockDepthChange("def main():"), 1);
  EXPECT_EQ(blockDepthChange("  while True:"), 1);
  EXPECT_EQ(blockDepthChange("  elif mode == 2:"), 0);
  EXPECT_EQ(blockDepthChange("end"), -1);
  EXPECT_EQ(blockDepthChange("textmsg(\"end\")  # end"), 0);
}

}  // namespace
}  // namespace rfgrasp::sim::urscript
