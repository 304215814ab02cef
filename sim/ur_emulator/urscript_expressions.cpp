// The expression half of the URScript parser (precedence climbing, one level per function).

#include "sim/ur_emulator/urscript_parser_impl.hpp"

namespace rfgrasp::sim::urscript::detail {
namespace {

ExprPtr node(Expr::Kind kind, int line) {
  auto e = std::make_unique<Expr>();
  e->kind = kind;
  e->line = line;
  return e;
}
ExprPtr binary(BinaryOp op, ExprPtr lhs, ExprPtr rhs) {
  auto e = node(Expr::Kind::kBinary, lhs->line);
  e->binary = op;
  e->args.push_back(std::move(lhs));
  e->args.push_back(std::move(rhs));
  return e;
}

}  // namespace

ScriptExpected<ExprPtr> Parser::expression() {
  if (++depth_ > kMaxDepth) return error(peek().line, "expression nested too deeply");
  auto e = orExpr();
  --depth_;
  return e;
}

ScriptExpected<ExprPtr> Parser::level(
    ScriptExpected<ExprPtr> (Parser::*sub)(),
    std::initializer_list<std::pair<std::string_view, BinaryOp>> ops, bool words) {
  auto lhs = (this->*sub)();
  if (!lhs) return lhs;
  while (true) {
    const Token& t = peek();
    const bool candidate = words ? t.kind == TokenKind::kName : t.kind == TokenKind::kOp;
    const std::pair<std::string_view, BinaryOp>* hit = nullptr;
    for (const auto& op : ops) {
      if (candidate && t.text == op.first) hit = &op;
    }
    if (hit == nullptr) return lhs;
    next();
    auto rhs = (this->*sub)();
    if (!rhs) return rhs;
    lhs = binary(hit->second, std::move(*lhs), std::move(*rhs));
  }
}
ScriptExpected<ExprPtr> Parser::orExpr() {
  return level(&Parser::andExpr, {{"or", BinaryOp::kOr}}, true);
}
ScriptExpected<ExprPtr> Parser::andExpr() {
  return level(&Parser::notExpr, {{"and", BinaryOp::kAnd}}, true);
}
ScriptExpected<ExprPtr> Parser::notExpr() {
  if (!isWord("not")) return comparison();
  const int line = next().line;
  if (++depth_ > kMaxDepth) return error(line, "expression nested too deeply");
  auto operand = notExpr();
  --depth_;
  if (!operand) return operand;
  auto e = node(Expr::Kind::kUnary, line);
  e->unary = UnaryOp::kNot;
  e->args.push_back(std::move(*operand));
  return e;
}
ScriptExpected<ExprPtr> Parser::comparison() {
  return level(&Parser::additive,
               {{"==", BinaryOp::kEq},
                {"!=", BinaryOp::kNe},
                {"<", BinaryOp::kLt},
                {"<=", BinaryOp::kLe},
                {">", BinaryOp::kGt},
                {">=", BinaryOp::kGe}},
               false);
}
ScriptExpected<ExprPtr> Parser::additive() {
  return level(&Parser::term, {{"+", BinaryOp::kAdd}, {"-", BinaryOp::kSub}}, false);
}
ScriptExpected<ExprPtr> Parser::term() {
  return level(&Parser::unaryExpr,
               {{"*", BinaryOp::kMul}, {"/", BinaryOp::kDiv}, {"%", BinaryOp::kMod}}, false);
}
ScriptExpected<ExprPtr> Parser::unaryExpr() {
  if (!isOp("-") && !isOp("+")) return postfix();
  const bool negate = next().text == "-";
  if (++depth_ > kMaxDepth) return error(peek().line, "expression nested too deeply");
  auto operand = unaryExpr();
  --depth_;
  if (!operand || !negate) return operand;
  auto e = node(Expr::Kind::kUnary, (*operand)->line);
  e->unary = UnaryOp::kNeg;
  e->args.push_back(std::move(*operand));
  return e;
}
ScriptExpected<ExprPtr> Parser::postfix() {
  auto e = primary();
  if (!e) return e;
  while (isOp("[")) {
    next();
    auto index = expression();
    if (!index) return index;
    if (auto ok = expectOp("]"); !ok) return std::unexpected(ok.error());
    auto ix = node(Expr::Kind::kIndex, (*e)->line);
    ix->args.push_back(std::move(*e));
    ix->args.push_back(std::move(*index));
    e = std::move(ix);
  }
  return e;
}
ScriptExpected<ExprPtr> Parser::primary() {
  const Token& t = peek();
  if (t.kind == TokenKind::kInt || t.kind == TokenKind::kFloat || t.kind == TokenKind::kString ||
      (t.kind == TokenKind::kName && (t.text == "True" || t.text == "False"))) {
    auto e = node(Expr::Kind::kLiteral, t.line);
    e->literal = t.kind == TokenKind::kInt      ? Value(t.int_value)
                 : t.kind == TokenKind::kFloat  ? Value(t.float_value)
                 : t.kind == TokenKind::kString ? Value(t.text)
                                                : Value(t.text == "True");
    next();
    return e;
  }
  if (t.kind == TokenKind::kName && !isKeyword(t.text)) {
    const Token& n = next();
    if (!isOp("(")) {
      auto e = node(Expr::Kind::kName, n.line);
      e->name = n.text;
      return e;
    }
    next();
    auto call = node(Expr::Kind::kCall, n.line);
    call->name = n.text;
    if (auto ok = items(")", call->args); !ok) return std::unexpected(ok.error());
    calls_.push_back({call->name, static_cast<int>(call->args.size()), call->line});
    return call;
  }
  if (isOp("(")) {
    next();
    auto e = expression();
    if (!e) return e;
    if (auto ok = expectOp(")"); !ok) return std::unexpected(ok.error());
    return e;
  }
  if (isOp("[")) {
    auto list = node(Expr::Kind::kList, next().line);
    if (auto ok = items("]", list->args); !ok) return std::unexpected(ok.error());
    return list;
  }
  return error(t.line, fmt::format("syntax error: expected an expression, found {}", describe(t)));
}
ScriptExpected<void> Parser::items(std::string_view close, std::vector<ExprPtr>& out) {
  while (!isOp(close)) {
    auto e = expression();
    if (!e) return std::unexpected(e.error());
    out.push_back(std::move(*e));
    if (!isOp(close)) {
      if (auto ok = expectOp(","); !ok) return std::unexpected(ok.error());
    }
  }
  next();
  return {};
}

}  // namespace rfgrasp::sim::urscript::detail
