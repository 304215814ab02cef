#pragma once
// The URScript lexer: source text to tokens with line numbers. URScript blocks end with `end`,
// not with indentation, so newlines are statement separators (ignored inside brackets).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "sim/ur_emulator/urscript_value.hpp"

namespace rfgrasp::sim::urscript {

enum class TokenKind {
  kName,     ///< identifier (keywords too: the parser tells them apart by text)
  kInt,      ///< integer literal (int_value)
  kFloat,    ///< float literal (float_value)
  kString,   ///< string literal, escapes resolved (text)
  kOp,       ///< punctuation or operator: ( ) [ ] , : = == != < <= > >= + - * / %
  kNewline,  ///< end of a statement
  kEof,
};

struct Token {
  TokenKind kind = TokenKind::kEof;
  std::string text;
  int line = 1;
  std::int32_t int_value = 0;
  double float_value = 0.0;
};

/// Splits `source` into tokens ending with kEof. Refuses (kCompile, naming the line) characters
/// outside URScript, unterminated strings and integer literals beyond 32 bits.
ScriptExpected<std::vector<Token>> tokenize(std::string_view source);

/// True for the words the grammar reserves (def, end, if, while, and, True, ...).
bool isKeyword(std::string_view word);

/// How many blocks the line opens minus how many it closes (def/if/while/sec/thread/for open,
/// end closes), for the primary interface, which collects a program until its outer `end`.
/// A line that does not tokenize counts 0 (the compiler reports it).
int blockDepthChange(std::string_view line);

}  // namespace rfgrasp::sim::urscript
