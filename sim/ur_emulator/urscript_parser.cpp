#include "sim/ur_emulator/urscript_parser.hpp"

#include "sim/ur_emulator/urscript_parser_impl.hpp"

namespace rfgrasp::sim::urscript {
namespace detail {

std::string describe(const Token& t) {
  if (t.kind == TokenKind::kNewline) return "end of line";
  if (t.kind == TokenKind::kEof) return "end of the script";
  if (t.kind == TokenKind::kString) return fmt::format("\"{}\"", t.text);
  return fmt::format("'{}'", t.text);
}

ScriptExpected<Program> Parser::program() {
  Program p;
  skipNewlines();
  if (isWord("def")) {
    auto main = def();
    if (!main) return std::unexpected(main.error());
    p.main = std::move(*main);
    skipNewlines();
    if (peek().kind != TokenKind::kEof) {
      return error(peek().line, fmt::format("a program is one outermost def ... end; found {} "
                                            "after its end",
                                            describe(peek())));
    }
  } else {
    p.main = std::make_unique<FunctionDef>();
    p.main->name = "<unnamed>";
    p.main->line = peek().line;
    auto body = block(*p.main, {});
    if (!body) return std::unexpected(body.error());
    p.main->body = std::move(*body);
    if (peek().kind != TokenKind::kEof) return error(peek().line, unexpected(peek()));
  }
  p.name = p.main->name;
  for (auto& f : nested_) {
    if (f->name == p.main->name || p.functions.contains(f->name)) {
      return error(f->line, fmt::format("function '{}' is defined twice", f->name));
    }
    p.functions[f->name] = std::move(f);
  }
  if (auto ok = resolveCalls(p); !ok) return std::unexpected(ok.error());
  return p;
}

ScriptExpected<void> Parser::resolveCalls(const Program& p) const {
  for (const Call& c : calls_) {
    const FunctionDef* fn = c.name == p.main->name ? p.main.get() : nullptr;
    if (auto it = p.functions.find(c.name); it != p.functions.end()) fn = it->second.get();
    if (fn != nullptr) {
      if (c.argc != static_cast<int>(fn->params.size())) {
        return error(c.line, fmt::format("{}() takes {} arguments, {} given", c.name,
                                         fn->params.size(), c.argc));
      }
    } else if (const Builtin* b = builtins_.find(c.name)) {
      if (c.argc < b->min_args || c.argc > b->max_args) {
        return error(c.line, b->min_args == b->max_args
                                 ? fmt::format("{}() takes {} arguments, {} given", c.name,
                                               b->min_args, c.argc)
                                 : fmt::format("{}() takes {} to {} arguments, {} given", c.name,
                                               b->min_args, b->max_args, c.argc));
      }
    } else {
      return error(c.line, fmt::format("unknown function '{}'", c.name));
    }
  }
  return {};
}

ScriptExpected<void> Parser::expectOp(std::string_view op) {
  if (!isOp(op)) {
    return error(peek().line,
                 fmt::format("syntax error: expected '{}', found {}", op, describe(peek())));
  }
  next();
  return {};
}
ScriptExpected<void> Parser::endOfStatement() {
  if (peek().kind == TokenKind::kEof) return {};
  if (peek().kind != TokenKind::kNewline) {
    return error(peek().line, fmt::format("syntax error: expected the end of the line, found {}",
                                          describe(peek())));
  }
  next();
  return {};
}
ScriptExpected<std::string> Parser::name(std::string_view what) {
  if (peek().kind != TokenKind::kName || isKeyword(peek().text)) {
    return error(peek().line,
                 fmt::format("syntax error: expected {}, found {}", what, describe(peek())));
  }
  return next().text;
}

ScriptExpected<std::unique_ptr<FunctionDef>> Parser::def() {
  auto fn = std::make_unique<FunctionDef>();
  fn->line = next().line;  // 'def'
  auto n = name("a function name");
  if (!n) return std::unexpected(n.error());
  fn->name = *n;
  if (auto ok = expectOp("("); !ok) return std::unexpected(ok.error());
  while (!isOp(")")) {
    auto param = name("a parameter name");
    if (!param) return std::unexpected(param.error());
    fn->params.push_back(*param);
    if (!isOp(")")) {
      if (auto ok = expectOp(","); !ok) return std::unexpected(ok.error());
    }
  }
  next();
  if (auto ok = expectOp(":"); !ok) return std::unexpected(ok.error());
  auto body = block(*fn, {"end"});
  if (!body && peek().kind == TokenKind::kEof) {
    return error(fn->line, fmt::format("def {}() has no matching end", fn->name));
  }
  if (!body) return std::unexpected(body.error());
  fn->body = std::move(*body);
  next();  // 'end'
  if (auto ok = endOfStatement(); !ok) return std::unexpected(ok.error());
  return fn;
}

ScriptExpected<Block> Parser::block(FunctionDef& fn,
                                    std::initializer_list<std::string_view> terminators) {
  Block out;
  while (true) {
    skipNewlines();
    if (peek().kind == TokenKind::kEof) {
      if (terminators.size() == 0) return out;
      return error(peek().line,
                   fmt::format("syntax error: the script ends before '{}'", *terminators.begin()));
    }
    for (auto word : terminators) {
      if (isWord(word)) return out;
    }
    auto s = statement(fn);
    if (!s) return std::unexpected(s.error());
    out.push_back(std::move(*s));
  }
}

ScriptExpected<Stmt> Parser::statement(FunctionDef& fn) {
  const Token& first = peek();
  Stmt s;
  s.line = first.line;
  if (first.kind == TokenKind::kName && isKeyword(first.text)) {
    const std::string& w = first.text;
    if (w == "def") {
      if (++depth_ > kMaxDepth) return error(s.line, "functions nested too deeply");
      auto nested = def();
      --depth_;
      if (!nested) return std::unexpected(nested.error());
      nested_.push_back(std::move(*nested));
      s.kind = Stmt::Kind::kDef;
      return s;
    }
    if (w == "if" || w == "while") return compound(fn, std::move(s));
    if (w == "return" || w == "halt" || w == "break" || w == "continue") {
      next();
      s.kind = w == "return"  ? Stmt::Kind::kReturn
               : w == "halt"  ? Stmt::Kind::kHalt
               : w == "break" ? Stmt::Kind::kBreak
                              : Stmt::Kind::kContinue;
      if (s.kind == Stmt::Kind::kReturn && peek().kind != TokenKind::kNewline &&
          peek().kind != TokenKind::kEof) {
        auto v = expression();
        if (!v) return std::unexpected(v.error());
        s.value = std::move(*v);
      }
      if (auto ok = endOfStatement(); !ok) return std::unexpected(ok.error());
      return s;
    }
    if (w == "global" || w == "local") {
      next();
      s.kind = Stmt::Kind::kAssign;
      s.scope = w == "global" ? Stmt::Scope::kGlobal : Stmt::Scope::kLocal;
      auto n = name("a variable name");
      if (!n) return std::unexpected(n.error());
      s.name = *n;
      if (s.scope == Stmt::Scope::kGlobal) fn.globals.insert(s.name);
      if (isOp("=")) {
        next();
        auto v = expression();
        if (!v) return std::unexpected(v.error());
        s.value = std::move(*v);
      }
      if (auto ok = endOfStatement(); !ok) return std::unexpected(ok.error());
      return s;
    }
    if (w == "sec" || w == "thread" || w == "for" || w == "run" || w == "join") {
      return error(s.line, fmt::format("'{}' is outside the URScript subset this controller "
                                       "emulator runs",
                                       w));
    }
    if (w != "not" && w != "True" && w != "False") return error(s.line, unexpected(first));
  }
  auto e = expression();
  if (!e) return std::unexpected(e.error());
  if (isOp("=")) {
    next();
    // The target: a name, or a name indexed one or more times.
    Expr* target = e->get();
    std::vector<ExprPtr> indices;
    while (target->kind == Expr::Kind::kIndex) {
      indices.insert(indices.begin(), std::move(target->args[1]));
      target = target->args[0].get();
    }
    if (target->kind != Expr::Kind::kName) {
      return error(s.line, "syntax error: only a variable or a list item can be assigned");
    }
    s.kind = Stmt::Kind::kAssign;
    s.name = target->name;
    s.indices = std::move(indices);
    auto v = expression();
    if (!v) return std::unexpected(v.error());
    s.value = std::move(*v);
  } else {
    s.kind = Stmt::Kind::kExpr;
    s.value = std::move(*e);
  }
  if (auto ok = endOfStatement(); !ok) return std::unexpected(ok.error());
  return s;
}

ScriptExpected<Stmt> Parser::compound(FunctionDef& fn, Stmt s) {
  const bool is_if = next().text == "if";
  s.kind = is_if ? Stmt::Kind::kIf : Stmt::Kind::kWhile;
  if (++depth_ > kMaxDepth) return error(s.line, "blocks nested too deeply");
  while (true) {
    auto cond = expression();
    if (!cond) return std::unexpected(cond.error());
    s.conditions.push_back(std::move(*cond));
    if (auto ok = expectOp(":"); !ok) return std::unexpected(ok.error());
    auto body = is_if ? block(fn, {"end", "elif", "else"}) : block(fn, {"end"});
    if (!body && peek().kind == TokenKind::kEof) {
      return error(s.line, fmt::format("this {} has no matching end", is_if ? "if" : "while"));
    }
    if (!body) return std::unexpected(body.error());
    s.blocks.push_back(std::move(*body));
    if (!is_if || !isWord("elif")) break;
    next();
  }
  if (is_if && isWord("else")) {
    next();
    if (auto ok = expectOp(":"); !ok) return std::unexpected(ok.error());
    auto body = block(fn, {"end"});
    if (!body && peek().kind == TokenKind::kEof) {
      return error(s.line, "this if has no matching end");
    }
    if (!body) return std::unexpected(body.error());
    s.blocks.push_back(std::move(*body));
  }
  --depth_;
  next();  // 'end' (block() stops only there, or fails)
  if (auto ok = endOfStatement(); !ok) return std::unexpected(ok.error());
  return s;
}

}  // namespace detail

ScriptExpected<Program> compile(std::string_view source, const BuiltinTable& builtins) {
  auto tokens = tokenize(source);
  if (!tokens) return std::unexpected(tokens.error());
  return detail::Parser(*tokens, builtins).program();
}

}  // namespace rfgrasp::sim::urscript
