#pragma once
// The syntax tree of a URScript program (the subset the emulator runs).

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "sim/ur_emulator/urscript_value.hpp"

namespace rfgrasp::sim::urscript {

enum class BinaryOp { kAdd, kSub, kMul, kDiv, kMod, kEq, kNe, kLt, kLe, kGt, kGe, kAnd, kOr };
enum class UnaryOp { kNeg, kNot };

struct Expr;
using ExprPtr = std::unique_ptr<Expr>;

struct Expr {
  enum class Kind { kLiteral, kName, kList, kIndex, kCall, kUnary, kBinary };
  Kind kind = Kind::kLiteral;
  int line = 0;
  Value literal;     ///< kLiteral
  std::string name;  ///< kName, kCall
  BinaryOp binary = BinaryOp::kAdd;
  UnaryOp unary = UnaryOp::kNeg;
  /// kList: the items; kCall: the arguments; kUnary: operand; kBinary: lhs, rhs;
  /// kIndex: the list, the index.
  std::vector<ExprPtr> args;
};

struct Stmt;
using Block = std::vector<Stmt>;

struct Stmt {
  enum class Kind { kExpr, kAssign, kIf, kWhile, kReturn, kHalt, kBreak, kContinue, kDef };
  /// An assignment's declaration: plain, `global x = ...` or `local x = ...`.
  enum class Scope { kDefault, kGlobal, kLocal };
  Kind kind = Kind::kExpr;
  int line = 0;
  Scope scope = Scope::kDefault;
  std::string name;              ///< kAssign target
  std::vector<ExprPtr> indices;  ///< kAssign: `name[i][j] = v`
  ExprPtr value;                 ///< kAssign value (null for a bare declaration), kExpr, kReturn
  /// kIf: one condition per `if`/`elif`; kWhile: the loop condition.
  std::vector<ExprPtr> conditions;
  /// kIf: one block per condition, then the `else` block if any; kWhile: the body.
  std::vector<Block> blocks;
};

/// A `def`: the program itself or a function nested in it.
struct FunctionDef {
  std::string name;
  std::vector<std::string> params;
  Block body;
  int line = 0;
  /// Names declared `global` anywhere in this function's own body (not in nested defs): an
  /// assignment to them writes the program's variable, not a local one.
  std::set<std::string> globals;
};

/// A compiled program: the outermost def (`main`) and every def nested in it, by name.
struct Program {
  std::string name;  ///< the outermost def's name ("<unnamed>" for bare statements)
  std::unique_ptr<FunctionDef> main;
  std::map<std::string, std::unique_ptr<FunctionDef>> functions;
};

}  // namespace rfgrasp::sim::urscript
