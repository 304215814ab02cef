#include "sim/ur_emulator/urscript_lexer.hpp"

#include <fmt/format.h>

#include <array>
#include <cctype>
#include <charconv>
#include <cstdlib>

namespace rfgrasp::sim::urscript {
namespace {

constexpr std::array<std::string_view, 22> kKeywords = {
    "def",      "end",   "if",     "elif", "else", "while", "return", "halt",
    "global",   "local", "and",    "or",   "not",  "True",  "False",  "break",
    "continue", "sec",   "thread", "for",  "run",  "join"};

bool isNameStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool isNameChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }
bool isDigit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

class Lexer {
 public:
  explicit Lexer(std::string_view src) : src_(src) {}

  ScriptExpected<std::vector<Token>> run() {
    while (pos_ < src_.size()) {
      const char c = src_[pos_];
      if (c == '\n') {
        if (nesting_ == 0) push(TokenKind::kNewline, "\n");
        ++line_;
        ++pos_;
      } else if (c == ' ' || c == '\t' || c == '\r') {
        ++pos_;
      } else if (c == '#') {
        while (pos_ < src_.size() && src_[pos_] != '\n') ++pos_;
      } else if (c == '\\' && pos_ + 1 < src_.size() && src_[pos_ + 1] == '\n') {
        pos_ += 2;  // an explicit line continuation
        ++line_;
      } else if (isNameStart(c)) {
        const std::size_t start = pos_;
        while (pos_ < src_.size() && isNameChar(src_[pos_])) ++pos_;
        push(TokenKind::kName, std::string(src_.substr(start, pos_ - start)));
      } else if (isDigit(c) || (c == '.' && pos_ + 1 < src_.size() && isDigit(src_[pos_ + 1]))) {
        if (auto ok = number(); !ok) return std::unexpected(ok.error());
      } else if (c == '"') {
        if (auto ok = string(); !ok) return std::unexpected(ok.error());
      } else if (auto ok = op(); !ok) {
        return std::unexpected(ok.error());
      }
    }
    push(TokenKind::kNewline, "\n");
    push(TokenKind::kEof, "");
    return std::move(tokens_);
  }

 private:
  void push(TokenKind kind, std::string text) {
    Token t;
    t.kind = kind;
    t.text = std::move(text);
    t.line = line_;
    tokens_.push_back(std::move(t));
  }

  ScriptExpected<void> number() {
    const std::size_t start = pos_;
    bool is_float = false;
    while (pos_ < src_.size() && isDigit(src_[pos_])) ++pos_;
    if (pos_ < src_.size() && src_[pos_] == '.') {
      is_float = true;
      ++pos_;
      while (pos_ < src_.size() && isDigit(src_[pos_])) ++pos_;
    }
    if (pos_ < src_.size() && (src_[pos_] == 'e' || src_[pos_] == 'E')) {
      std::size_t p = pos_ + 1;
      if (p < src_.size() && (src_[p] == '+' || src_[p] == '-')) ++p;
      if (p < src_.size() && isDigit(src_[p])) {
        is_float = true;
        pos_ = p;
        while (pos_ < src_.size() && isDigit(src_[pos_])) ++pos_;
      }
    }
    if (pos_ < src_.size() && isNameChar(src_[pos_])) {
      return scriptFail(
          ScriptError::Kind::kCompile, line_,
          fmt::format("malformed number '{}{}'", src_.substr(start, pos_ - start), src_[pos_]));
    }
    const std::string text(src_.substr(start, pos_ - start));
    push(is_float ? TokenKind::kFloat : TokenKind::kInt, text);
    if (is_float) {
      tokens_.back().float_value = std::strtod(text.c_str(), nullptr);
      return {};
    }
    std::int64_t v = 0;
    auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || v > 2147483647LL) {
      return scriptFail(ScriptError::Kind::kCompile, line_,
                        fmt::format("integer literal {} does not fit in 32 bits", text));
    }
    tokens_.back().int_value = static_cast<std::int32_t>(v);
    return {};
  }

  ScriptExpected<void> string() {
    const int start_line = line_;
    ++pos_;
    std::string out;
    while (pos_ < src_.size() && src_[pos_] != '"') {
      char c = src_[pos_++];
      if (c == '\n') break;
      if (c == '\\' && pos_ < src_.size()) {
        const char e = src_[pos_++];
        c = e == 'n' ? '\n' : e == 't' ? '\t' : e;
      }
      out.push_back(c);
    }
    if (pos_ >= src_.size() || src_[pos_] != '"') {
      return scriptFail(ScriptError::Kind::kCompile, start_line, "unterminated string literal");
    }
    ++pos_;
    push(TokenKind::kString, std::move(out));
    return {};
  }

  ScriptExpected<void> op() {
    static constexpr std::array<std::string_view, 4> kTwo = {"==", "!=", "<=", ">="};
    const std::string_view two = src_.substr(pos_, 2);
    for (auto t : kTwo) {
      if (two == t) {
        push(TokenKind::kOp, std::string(t));
        pos_ += 2;
        return {};
      }
    }
    const char c = src_[pos_];
    static constexpr std::string_view kOne = "()[],:=<>+-*/%";
    if (kOne.find(c) == std::string_view::npos) {
      const unsigned code = static_cast<unsigned char>(c);
      return scriptFail(ScriptError::Kind::kCompile, line_,
                        std::isprint(static_cast<int>(code))
                            ? fmt::format("unexpected character '{}'", c)
                            : fmt::format("unexpected byte 0x{:02x}", code));
    }
    if (c == '(' || c == '[') ++nesting_;
    if ((c == ')' || c == ']') && nesting_ > 0) --nesting_;
    push(TokenKind::kOp, std::string(1, c));
    ++pos_;
    return {};
  }

  std::string_view src_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int nesting_ = 0;  // open ( and [: newlines inside them do not end a statement
  std::vector<Token> tokens_;
};

}  // namespace

bool isKeyword(std::string_view word) {
  for (auto k : kKeywords) {
    if (k == word) return true;
  }
  return false;
}

ScriptExpected<std::vector<Token>> tokenize(std::string_view source) { return Lexer(source).run(); }

int blockDepthChange(std::string_view line) {
  auto tokens = tokenize(line);
  if (!tokens) return 0;
  int depth = 0;
  bool first = true;
  for (const Token& t : *tokens) {
    if (t.kind == TokenKind::kNewline) {
      first = true;
      continue;
    }
    if (t.kind == TokenKind::kName && first &&
        (t.text == "def" || t.text == "if" || t.text == "while" || t.text == "sec" ||
         t.text == "thread" || t.text == "for")) {
      ++depth;
    } else if (t.kind == TokenKind::kName && t.text == "end") {
      --depth;
    }
    first = false;
  }
  return depth;
}

}  // namespace rfgrasp::sim::urscript
