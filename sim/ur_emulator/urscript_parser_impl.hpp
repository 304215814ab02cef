#pragma once
// The URScript parser's internals, shared by the files that implement it (statements in
// urscript_parser.cpp, expressions in urscript_expressions.cpp). Not part of the interface.

#include <fmt/format.h>

#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include "sim/ur_emulator/urscript_ast.hpp"
#include "sim/ur_emulator/urscript_builtins.hpp"
#include "sim/ur_emulator/urscript_lexer.hpp"

namespace rfgrasp::sim::urscript::detail {

/// Blocks, defs and expressions nest at most this deep (a hostile script cannot exhaust the
/// stack).
inline constexpr int kMaxDepth = 100;

/// A token as error messages name it.
std::string describe(const Token& t);

/// A recursive-descent parser over the token list; program() is the whole job.
class Parser {
 public:
  Parser(const std::vector<Token>& tokens, const BuiltinTable& builtins)
      : t_(tokens), builtins_(builtins) {}

  ScriptExpected<Program> program();

 private:
  struct Call {
    std::string name;
    int argc = 0;
    int line = 0;
  };

  const Token& peek(std::size_t k = 0) const { return t_[std::min(pos_ + k, t_.size() - 1)]; }
  const Token& next() {
    const Token& t = peek();
    if (pos_ < t_.size() - 1) ++pos_;
    return t;
  }
  bool isOp(std::string_view op, std::size_t k = 0) const {
    return peek(k).kind == TokenKind::kOp && peek(k).text == op;
  }
  bool isWord(std::string_view word) const {
    return peek().kind == TokenKind::kName && peek().text == word;
  }
  void skipNewlines() {
    while (peek().kind == TokenKind::kNewline) next();
  }
  static std::unexpected<ScriptError> error(int line, std::string message) {
    return scriptFail(ScriptError::Kind::kCompile, line, std::move(message));
  }
  static std::string unexpected(const Token& t) {
    return fmt::format("syntax error: unexpected {}", describe(t));
  }
  ScriptExpected<void> expectOp(std::string_view op);
  ScriptExpected<void> endOfStatement();
  ScriptExpected<std::string> name(std::string_view what);
  /// Checks every call against the program's defs and the builtins.
  ScriptExpected<void> resolveCalls(const Program& p) const;

  // Statements (urscript_parser.cpp).
  ScriptExpected<std::unique_ptr<FunctionDef>> def();
  /// Statements until one of `terminators` starts a line (or the script ends: an error when
  /// a terminator was expected).
  ScriptExpected<Block> block(FunctionDef& fn, std::initializer_list<std::string_view> terminators);
  ScriptExpected<Stmt> statement(FunctionDef& fn);
  /// if/elif/else/end and while/end.
  ScriptExpected<Stmt> compound(FunctionDef& fn, Stmt s);

  // Expressions (urscript_expressions.cpp), lowest precedence first.
  ScriptExpected<ExprPtr> expression();
  /// One precedence level of left-associative binary operators.
  ScriptExpected<ExprPtr> level(ScriptExpected<ExprPtr> (Parser::*sub)(),
                                std::initializer_list<std::pair<std::string_view, BinaryOp>> ops,
                                bool words);
  ScriptExpected<ExprPtr> orExpr();
  ScriptExpected<ExprPtr> andExpr();
  ScriptExpected<ExprPtr> notExpr();
  ScriptExpected<ExprPtr> comparison();
  ScriptExpected<ExprPtr> additive();
  ScriptExpected<ExprPtr> term();
  ScriptExpected<ExprPtr> unaryExpr();
  ScriptExpected<ExprPtr> postfix();
  ScriptExpected<ExprPtr> primary();
  /// Comma-separated expressions up to `close` (consumed).
  ScriptExpected<void> items(std::string_view close, std::vector<ExprPtr>& out);

  const std::vector<Token>& t_;
  const BuiltinTable& builtins_;
  std::size_t pos_ = 0;
  int depth_ = 0;
  std::vector<std::unique_ptr<FunctionDef>> nested_;
  std::vector<Call> calls_;
};

}  // namespace rfgrasp::sim::urscript::detail
