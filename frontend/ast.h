// The abstract syntax tree of ILMR task files and skill files, with exact
// source ranges. The parser builds it (also for broken files: nodes it could
// not parse are kind Error); the checker fills the `sema` fields (what a name
// resolved to, which form of a command matched); the lowering reads them.
//
// Shape: a Level is a list of Blocks that run concurrently (split by empty
// lines); a Block is a list of statements its cursor walks; `if` and `while`
// own a nested Level. Names are stored lowercase (the language is
// case-insensitive); the original spelling is in the source at `range`.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "grammar/command_catalog.h"
#include "grammar/source.h"

namespace ilmr {

enum class ExprKind : uint8_t {
  Number,  // 0.3
  Name,    // door, turns, lowbattery (variable or model identifier/parameter)
  Field,   // door.x  (an extension: status, ok, x, y, h, value, dist)
  Unary,   // -x
  Binary,  // a + b, a < b
  Error,   // could not be parsed; a diagnostic was given
};

// The binary operators and their spellings; the comparisons come last.
// clang-format off
#define ILMR_BINARY_OPERATORS(X) \
  X(Add, "+") X(Sub, "-") X(Mul, "*") X(Div, "/") \
  X(Lt, "<") X(Le, "<=") X(Gt, ">") X(Ge, ">=") X(Eq, "==") X(Ne, "!=")
// clang-format on
enum class BinOp : uint8_t { ILMR_BINARY_OPERATORS(ILMR_ENUMERATOR) };
inline constexpr std::string_view kBinOpSpellings[] = {ILMR_BINARY_OPERATORS(ILMR_ENUM_NAME)};
std::string_view BinOpSpelling(BinOp op);
bool IsComparison(BinOp op);

struct Expr {
  ExprKind kind = ExprKind::Error;
  SourceRange range;
  double number = 0;          // Number
  std::string name;           // Name, Field (the variable)
  std::string field;          // Field
  BinOp op = BinOp::Add;      // Binary; Unary uses Sub for negation
  std::unique_ptr<Expr> lhs;  // Binary lhs, Unary operand
  std::unique_ptr<Expr> rhs;  // Binary rhs
};

// What an argument turned out to be, decided by the checker against the
// catalog form and the robot model.
enum class ArgRole : uint8_t {
  Unresolved,
  Number,      // numeric expression
  Variable,    // a variable as a whole
  Keyword,     // one of the parameter's choices (text in `word`)
  Sensor,      // model device (device_id set)
  Object,      // model object
  Identifier,  // model identifier (value in `const_value`)
  Name,        // free name (path, file, position)
  Text,        // raw text (break)
};

struct Arg {
  SourceRange range;
  std::string key;  // "d" for `d=90`; empty when positional
  SourceRange key_range;
  std::unique_ptr<Expr> value;  // null for Text arguments
  std::string text;             // raw source text (break), lowercase
  // sema
  ArgRole role = ArgRole::Unresolved;
  int param = -1;          // index into the matched form's params
  std::string word;        // lowercase bare word for Keyword/Name/Sensor/Object/Identifier
  double const_value = 0;  // folded literal value where known
  bool is_const = false;
  int device_id = -1;
};

enum class StmtKind : uint8_t {
  Command,   // [v =] name [( args )]  — an elementary command or a skill call
  Assign,    // v = expr
  If,        // if (cond) NL level endif
  While,     // [v =] while (cond) NL level endwhile
  Priority,  // priority = highest
  Check,     // check NL level checkend  (checked, never run)
  Error,     // a line that could not be parsed
};

// What a Command statement (or an Assign whose value is a lone name) calls.
enum class CallTarget : uint8_t { Unresolved, Command, Skill };

struct Level;

struct Block {
  SourceRange range;
  std::vector<struct Stmt> stmts;
};

struct Level {
  std::vector<Block> blocks;
};

struct Stmt {
  StmtKind kind = StmtKind::Error;
  SourceRange range;  // the whole statement (for if/while: opener to closer)

  // Bound variable of Command and While (`v = ...`), target of Assign.
  std::string binding;
  SourceRange binding_range;

  // Command
  std::string callee;
  SourceRange callee_range;
  bool has_parens = false;
  std::vector<Arg> args;

  // Assign value; If/While condition.
  std::unique_ptr<Expr> expr;

  // If / While / Check body and where its closer stands.
  std::unique_ptr<Level> body;
  SourceRange opener_range;  // the `if`/`while`/`check` keyword
  SourceRange closer_range;  // `endif`/`endwhile`/`checkend`; invalid when missing

  // sema (filled by the checker)
  CallTarget target = CallTarget::Unresolved;
  CommandId command = CommandId::kCount;
  int form = -1;                      // index of the matched form in the command's spec
  int skill = -1;                     // index into the checked program's skill table
  bool assign_is_skill_call = false;  // `Over = Takebox` where Takebox is a skill
};

struct SkillParam {
  std::string name;
  SourceRange range;
};

// `Name:` or `Name(p1, p2):` followed by its body, up to the next header or
// the end of the file (seed Figure 56's TURN1:).
struct SkillDef {
  std::string name;
  SourceRange name_range;
  SourceRange range;
  std::vector<SkillParam> params;
  Level body;
};

struct Ast {
  FileId file = kNoFile;
  Level main;  // the task; empty in a skill-only file
  std::vector<SkillDef> skills;
};

}  // namespace ilmr
