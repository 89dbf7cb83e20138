// The ILMR recursive-descent parser (see parser.h). One function per
// syntactic production of grammar/ilmr.ebnf, each quoting it; a test checks
// that the quoted rule names and the grammar's agree.
//
// Error recovery: a broken line gets one diagnostic (ErrorAt suppresses more
// on a line that already has one, lexical or syntactic) and the parser skips
// to its end. A broken `if`/`while` opener still opens its block, so its body
// and closer do not cascade into more errors. Closers are matched against a
// stack of open blocks: a closer that closes an outer block ends the inner one
// (ParseCrossedBlock), one that closes nothing is ParseUnmatchedClose. Blocks
// deeper than limits::kMaxNesting are skipped line by line without recursion.
#include "frontend/parser.h"

#include <algorithm>
#include <cctype>
#include <optional>
#include <string>
#include <unordered_set>

#include "frontend/lexer.h"
#include "grammar/ascii.h"
#include "grammar/fields.h"
#include "grammar/limits.h"

namespace ilmr {
namespace {

using ExprPtr = std::unique_ptr<Expr>;

// "a field name (`status`, `ok`, … or `dist`)", from grammar/fields.def.
std::string FieldNameList() {
  std::string out = "a field name (";
  for (size_t i = 0; i < kFieldNames.size(); ++i) {
    if (i > 0) out += i + 1 == kFieldNames.size() ? " or " : ", ";
    out += "`" + std::string(kFieldNames[i]) + "`";
  }
  return out + ")";
}

// The block constructs' closer vocabulary: the opener keyword, its closer,
// the opener's word for messages, and the diagnostic for a missing closer.
// Every question the parser asks about openers and closers reads this.
struct BlockSyntax {
  TokenKind opener;
  TokenKind closer;
  std::string_view opener_word;
  DiagId missing_closer;
};
constexpr BlockSyntax kBlockSyntax[] = {
    {TokenKind::KwIf, TokenKind::KwEndif, "if", DiagId::ParseExpectedEndif},
    {TokenKind::KwWhile, TokenKind::KwEndwhile, "while", DiagId::ParseExpectedEndwhile},
    {TokenKind::KwCheck, TokenKind::KwCheckend, "check", DiagId::ParseExpectedCheckend},
};
constexpr size_t kBlockKinds = std::size(kBlockSyntax);

// The row whose closer (or opener) is `k`, or nullptr.
const BlockSyntax* BlockOfCloser(TokenKind k) {
  for (const BlockSyntax& b : kBlockSyntax) {
    if (b.closer == k) return &b;
  }
  return nullptr;
}
const BlockSyntax* BlockOfOpener(TokenKind k) {
  for (const BlockSyntax& b : kBlockSyntax) {
    if (b.opener == k) return &b;
  }
  return nullptr;
}

bool IsCloser(TokenKind k) {
  return BlockOfCloser(k) != nullptr;
}

bool IsKeyword(TokenKind k) {
  return k >= TokenKind::KwIf;
}

// The opener word a closer belongs to, for messages.
std::string_view OpenerOf(TokenKind closer) {
  return BlockOfCloser(closer)->opener_word;
}

// The closer's row number (owed_closers_ is indexed by it).
size_t CloserIndex(TokenKind closer) {
  return static_cast<size_t>(BlockOfCloser(closer) - kBlockSyntax);
}

ExprPtr MakeExpr(ExprKind kind, SourceRange range) {
  auto e = std::make_unique<Expr>();
  e->kind = kind;
  e->range = range;
  return e;
}

ExprPtr MakeBinary(BinOp op, ExprPtr lhs, ExprPtr rhs) {
  auto e = MakeExpr(ExprKind::Binary, SourceRange::Join(lhs->range, rhs->range));
  e->op = op;
  e->lhs = std::move(lhs);
  e->rhs = std::move(rhs);
  return e;
}

// A block that is open while its body is parsed.
struct OpenBlock {
  TokenKind closer;
  uint32_t line;
  // A bare word in the body that looks like a misspelt closer (`endiff`).
  SourceRange near_closer;
};

// Misspellings this close to a closer get a did-you-mean when it is missing.
constexpr size_t kCloserTypoDistance = 2;

class Parser {
 public:
  Parser(const SourceManager& sm, FileId file, DiagnosticEngine& diags)
      : sm_(sm), file_(file), diags_(diags) {
    size_t before = diags.All().size();
    tokens_ = Lex(sm, file, diags);
    for (size_t i = before; i < diags.All().size(); ++i) {
      lex_error_lines_.insert(LineOf(diags.All()[i].range));
    }
  }

  Ast ParseFile();

 private:
  // ---- tokens ----
  const Token& Peek(size_t ahead = 0) const {
    return tokens_[std::min(pos_ + ahead, tokens_.size() - 1)];
  }
  bool At(TokenKind k) const { return Peek().kind == k; }
  const Token& Advance() {
    const Token& t = tokens_[pos_];
    if (pos_ + 1 < tokens_.size()) ++pos_;
    return t;
  }
  bool Match(TokenKind k) {
    if (!At(k)) return false;
    Advance();
    return true;
  }
  bool AtLineEnd(size_t ahead = 0) const {
    TokenKind k = Peek(ahead).kind;
    return k == TokenKind::Newline || k == TokenKind::Eof;
  }
  uint32_t LineOf(SourceRange r) const { return r.Valid() ? sm_.Begin(r).line : 0; }

  // ---- errors and recovery ----
  template <typename... Args>
  void ErrorAt(const Token& t, DiagId id, const Args&... args) {
    uint32_t line = LineOf(t.range);
    if (t.kind == TokenKind::Error || line == reported_line_ || lex_error_lines_.count(line))
      return;
    reported_line_ = line;
    diags_.Emit(id, t.range, args...);
  }
  std::string Describe(const Token& t) const;
  SourceRange SkipLine();
  void FinishLine();
  void FinishSimple(Stmt& s, SourceRange line_start);
  bool AtSkillHeader() const;
  bool IsOpen(TokenKind closer) const;
  bool AtLevelEnd() const;
  void ReportUnmatched();
  TokenKind LineOpensOrCloses() const;
  void SkipNested();

  // ---- productions ----
  SkillDef ParseSkillDef();
  bool ParseSkillHeader(SkillDef& skill);
  Level ParseLevel();
  Block ParseBlock();
  Stmt ParseStatementLine();
  Stmt ParseSimpleStmt();
  Stmt ParseIf();
  Stmt ParseWhile();
  Stmt ParseCheck();
  bool OpenNested(Stmt& s);
  void ParseBody(Stmt& s, TokenKind closer);
  void ParseCloser(Stmt& s, TokenKind closer, SourceRange near_closer);
  void NoteNearCloser(const Stmt& call);
  void AddCloserHint(Diagnostic& d, TokenKind closer, SourceRange near_closer);
  ExprPtr ParseCondLine();
  Stmt ParsePriority();
  void ParseBinding(Stmt& s);
  Stmt ParseAssign();
  Stmt ParseCall();
  bool ParseBreakArgs(Stmt& s);
  bool ParseArgList(Stmt& s);
  bool ParseArg(Arg& arg);
  ExprPtr ParseCond();
  ExprPtr ParseExpr();
  std::optional<BinOp> ParseCompOp();
  ExprPtr ParseSum();
  ExprPtr ParseTerm();
  ExprPtr ParseUnary();
  ExprPtr ParsePrimary();
  ExprPtr ParseNameExpr();
  bool ParseField(Expr& e);

  const SourceManager& sm_;
  FileId file_;
  DiagnosticEngine& diags_;
  std::vector<Token> tokens_;
  size_t pos_ = 0;
  std::unordered_set<uint32_t> lex_error_lines_;
  uint32_t reported_line_ = 0;
  std::vector<OpenBlock> open_;
  int expr_depth_ = 0;
  // Closers owed by blocks that a crossed closer ended early: the stray
  // closer that follows is the same mistake and gets no second diagnostic.
  int owed_closers_[kBlockKinds] = {};
};

std::string Parser::Describe(const Token& t) const {
  switch (t.kind) {
    case TokenKind::Identifier:
    case TokenKind::Number:
    case TokenKind::Text:
      return fmt::format("`{}`", t.text);
    default:
      break;
  }
  if (IsKeyword(t.kind)) return fmt::format("`{}`", AsciiLower(t.text));
  return std::string(TokenName(t.kind));
}

// Skips the rest of the current line and its Newline; returns the range of
// the skipped tokens (invalid when there were none).
SourceRange Parser::SkipLine() {
  SourceRange skipped;
  if (At(TokenKind::BlankLine)) {
    Advance();
    return skipped;
  }
  while (!AtLineEnd()) skipped = SourceRange::Join(skipped, Advance().range);
  Match(TokenKind::Newline);
  return skipped;
}

void Parser::FinishLine() {
  if (Match(TokenKind::Newline) || At(TokenKind::Eof)) return;
  ErrorAt(Peek(), DiagId::ParseTrailingTokens, Describe(Peek()));
  SkipLine();
}

// A simple statement's line: a broken one becomes an Error node covering the
// whole line.
void Parser::FinishSimple(Stmt& s, SourceRange line_start) {
  if (s.kind != StmtKind::Error) {
    FinishLine();
    return;
  }
  SourceRange rest = SkipLine();
  s.range = SourceRange::Join(SourceRange::Join(line_start, s.range), rest);
}

// A header line starts with a name and holds a `:` (no statement does).
bool Parser::AtSkillHeader() const {
  if (!At(TokenKind::Identifier)) return false;
  for (size_t i = 1; !AtLineEnd(i); ++i) {
    if (Peek(i).kind == TokenKind::Colon) return true;
  }
  return false;
}

bool Parser::IsOpen(TokenKind closer) const {
  for (const auto& o : open_) {
    if (o.closer == closer) return true;
  }
  return false;
}

// A level ends at the end of the file, at a skill header, or at a closer
// that closes one of the open blocks.
bool Parser::AtLevelEnd() const {
  return At(TokenKind::Eof) || AtSkillHeader() || (IsCloser(Peek().kind) && IsOpen(Peek().kind));
}

void Parser::ReportUnmatched() {
  const Token& t = Peek();
  int& owed = owed_closers_[CloserIndex(t.kind)];
  if (owed > 0) {
    --owed;
  } else {
    ErrorAt(t, DiagId::ParseUnmatchedClose, AsciiLower(t.text), OpenerOf(t.kind));
  }
  SkipLine();
}

// Whether the current line opens a block (returns KwIf for any opener), closes
// one (its closer kind), or neither (Eof).
TokenKind Parser::LineOpensOrCloses() const {
  TokenKind first = Peek().kind;
  if (first == TokenKind::Identifier && Peek(1).kind == TokenKind::Assign) first = Peek(2).kind;
  if (BlockOfOpener(first)) return TokenKind::KwIf;
  return IsCloser(Peek().kind) ? Peek().kind : TokenKind::Eof;
}

// Skips a block nested too deeply, from its opener line to its closer line,
// counting openers and closers instead of recursing.
void Parser::SkipNested() {
  int depth = 1;
  SkipLine();
  while (depth > 0 && !At(TokenKind::Eof) && !AtSkillHeader()) {
    TokenKind k = LineOpensOrCloses();
    if (k == TokenKind::KwIf) ++depth;
    if (IsCloser(k)) --depth;
    SkipLine();
  }
}

// file = level { skill_def } ;
Ast Parser::ParseFile() {
  Ast ast;
  ast.file = file_;
  ast.main = ParseLevel();
  while (!At(TokenKind::Eof)) {
    if (AtSkillHeader()) {
      ast.skills.push_back(ParseSkillDef());
    } else {
      SkipLine();
    }
  }
  return ast;
}

// skill_def = skill_header NL level ;
SkillDef Parser::ParseSkillDef() {
  SkillDef skill;
  const Token& name = Peek();
  skill.name = AsciiLower(name.text);
  skill.name_range = name.range;
  skill.range = name.range;
  if (ParseSkillHeader(skill)) {
    FinishLine();
  } else {
    ErrorAt(Peek(), DiagId::ParseBadSkillHeader);
    SkipLine();
  }
  skill.body = ParseLevel();
  for (const auto& b : skill.body.blocks) skill.range = SourceRange::Join(skill.range, b.range);
  return skill;
}

// skill_header = name [ "(" [ name { "," name } ] ")" ] ":" ;
bool Parser::ParseSkillHeader(SkillDef& skill) {
  Advance();
  if (Match(TokenKind::LParen) && !Match(TokenKind::RParen)) {
    do {
      if (!At(TokenKind::Identifier)) return false;
      if (skill.params.size() >= limits::kMaxArguments) {
        ErrorAt(Peek(), DiagId::ParseTooManyArguments, limits::kMaxArguments);
        while (!AtLineEnd()) Advance();
        return true;
      }
      const Token& p = Advance();
      skill.params.push_back({AsciiLower(p.text), p.range});
    } while (Match(TokenKind::Comma));
    if (!Match(TokenKind::RParen)) return false;
  }
  if (!At(TokenKind::Colon)) return false;
  skill.range = SourceRange::Join(skill.range, Advance().range);
  return AtLineEnd();
}

// level = { blank_line | NL } [ block { blank_line { blank_line | NL } [ block ] } ] ;
Level Parser::ParseLevel() {
  Level level;
  while (!AtLevelEnd()) {
    if (Match(TokenKind::BlankLine) || Match(TokenKind::Newline)) continue;
    if (IsCloser(Peek().kind)) {
      ReportUnmatched();
      continue;
    }
    level.blocks.push_back(ParseBlock());
  }
  return level;
}

// block = statement_line { statement_line | NL } ;
Block Parser::ParseBlock() {
  Block block;
  while (!AtLevelEnd() && !At(TokenKind::BlankLine)) {
    if (Match(TokenKind::Newline)) continue;
    if (IsCloser(Peek().kind)) {
      ReportUnmatched();
      continue;
    }
    size_t before = pos_;
    block.stmts.push_back(ParseStatementLine());
    block.range = SourceRange::Join(block.range, block.stmts.back().range);
    if (pos_ == before) Advance();
  }
  return block;
}

// statement_line = if_stmt | while_stmt | check_stmt | simple_stmt NL ;
Stmt Parser::ParseStatementLine() {
  TokenKind first = Peek().kind;
  bool bound = first == TokenKind::Identifier && Peek(1).kind == TokenKind::Assign;
  TokenKind after = bound ? Peek(2).kind : first;
  if (after == TokenKind::KwWhile) return ParseWhile();
  if (after == TokenKind::KwIf || after == TokenKind::KwCheck) {
    if (bound) {
      ErrorAt(Peek(2), DiagId::ParseBadBinding, AsciiLower(Peek(2).text));
      Advance();
      Advance();
    }
    return after == TokenKind::KwIf ? ParseIf() : ParseCheck();
  }
  SourceRange line_start = Peek().range;
  Stmt s = ParseSimpleStmt();
  FinishSimple(s, line_start);
  return s;
}

// simple_stmt = priority_stmt | assign_stmt | call ;
Stmt Parser::ParseSimpleStmt() {
  const Token& t = Peek();
  if (t.kind == TokenKind::KwPriority) return ParsePriority();
  if (t.kind == TokenKind::Identifier && Peek(1).kind == TokenKind::Assign) return ParseAssign();
  if (t.kind == TokenKind::Identifier) return ParseCall();
  ErrorAt(t, DiagId::ParseExpected, "a command, a variable or a control statement", Describe(t));
  Stmt s;
  s.range = t.range;
  return s;
}

// Checks the nesting limit for the block opened at the current token. Past
// it the whole block is skipped and `s` becomes an Error node.
bool Parser::OpenNested(Stmt& s) {
  if (open_.size() < static_cast<size_t>(limits::kMaxNesting)) return true;
  diags_.Emit(DiagId::ParseNestingTooDeep, Peek().range, limits::kMaxNesting);
  reported_line_ = LineOf(Peek().range);
  s.kind = StmtKind::Error;
  SkipNested();
  return false;
}

// The condition line of `if`/`while`: a broken condition is an Error
// expression and the block still opens.
ExprPtr Parser::ParseCondLine() {
  SourceRange start = Peek().range;
  ExprPtr cond = ParseCond();
  if (cond) {
    FinishLine();
    return cond;
  }
  return MakeExpr(ExprKind::Error, SourceRange::Join(start, SkipLine()));
}

// if_stmt = "if" cond NL level "endif" ;
Stmt Parser::ParseIf() {
  Stmt s;
  s.kind = StmtKind::If;
  s.opener_range = s.range = Peek().range;
  if (!OpenNested(s)) return s;
  Advance();
  s.expr = ParseCondLine();
  ParseBody(s, TokenKind::KwEndif);
  return s;
}

// while_stmt = [ binding ] "while" cond NL level "endwhile" ;
Stmt Parser::ParseWhile() {
  Stmt s;
  s.kind = StmtKind::While;
  if (At(TokenKind::Identifier)) ParseBinding(s);
  s.opener_range = Peek().range;
  s.range = SourceRange::Join(s.binding_range, s.opener_range);
  if (!OpenNested(s)) return s;
  Advance();
  s.expr = ParseCondLine();
  ParseBody(s, TokenKind::KwEndwhile);
  return s;
}

// check_stmt = "check" NL level "checkend" ;
Stmt Parser::ParseCheck() {
  Stmt s;
  s.kind = StmtKind::Check;
  s.opener_range = s.range = Peek().range;
  if (!OpenNested(s)) return s;
  Advance();
  FinishLine();
  ParseBody(s, TokenKind::KwCheckend);
  return s;
}

void Parser::ParseBody(Stmt& s, TokenKind closer) {
  open_.push_back({closer, LineOf(s.opener_range), {}});
  s.body = std::make_unique<Level>(ParseLevel());
  SourceRange near_closer = open_.back().near_closer;
  open_.pop_back();
  for (const auto& b : s.body->blocks) s.range = SourceRange::Join(s.range, b.range);
  ParseCloser(s, closer, near_closer);
}

// The end of a block: its own closer; a closer of an outer block (crossed:
// this block ends here and the outer one takes the closer); or the end of the
// file or of the skill (missing closer, reported at the opener).
void Parser::ParseCloser(Stmt& s, TokenKind closer, SourceRange near_closer) {
  const Token& t = Peek();
  uint32_t line = LineOf(s.opener_range);
  if (t.kind == closer) {
    s.closer_range = Advance().range;
    s.range = SourceRange::Join(s.range, s.closer_range);
    FinishLine();
    return;
  }
  if (IsCloser(t.kind)) {
    uint32_t outer = 0;
    for (const auto& o : open_) {
      if (o.closer == t.kind) outer = o.line;
    }
    Diagnostic& d = diags_.Emit(DiagId::ParseCrossedBlock, t.range, TokenName(t.kind),
                                OpenerOf(t.kind), outer, OpenerOf(closer), line);
    AddCloserHint(d, closer, near_closer);
    reported_line_ = LineOf(t.range);
    ++owed_closers_[CloserIndex(closer)];
    return;
  }
  Diagnostic& d = diags_.Emit(BlockOfCloser(closer)->missing_closer, s.opener_range, line);
  AddCloserHint(d, closer, near_closer);
}

void Parser::AddCloserHint(Diagnostic& d, TokenKind closer, SourceRange near_closer) {
  if (near_closer.Valid()) {
    d.notes.push_back({near_closer, fmt::format("did you mean `{}`?", TokenName(closer))});
  }
}

// Remembers a bare word like `endiff` inside a block for ParseCloser's hint.
void Parser::NoteNearCloser(const Stmt& call) {
  if (open_.empty() || open_.back().near_closer.Valid()) return;
  std::string_view closer = TokenName(open_.back().closer);
  if (EditDistance(call.callee, closer) <= kCloserTypoDistance) {
    open_.back().near_closer = call.callee_range;
  }
}

// priority_stmt = "priority" "=" "highest" ;
Stmt Parser::ParsePriority() {
  Stmt s;
  s.range = Advance().range;
  if (!At(TokenKind::Assign)) {
    ErrorAt(Peek(), DiagId::ParseExpected, "`=` in `priority = highest`", Describe(Peek()));
    return s;
  }
  Advance();
  const Token& t = Peek();
  if (t.kind != TokenKind::Identifier || AsciiLower(t.text) != "highest") {
    ErrorAt(t, DiagId::ParseBadPriority, AtLineEnd() ? std::string() : AsciiLower(t.text));
    return s;
  }
  s.kind = StmtKind::Priority;
  s.range = SourceRange::Join(s.range, Advance().range);
  return s;
}

// binding = name "=" ;
void Parser::ParseBinding(Stmt& s) {
  const Token& v = Advance();
  s.binding = AsciiLower(v.text);
  s.binding_range = v.range;
  s.range = SourceRange::Join(s.range, v.range);
  Advance();
}

// assign_stmt = binding ( call | expr ) ;
Stmt Parser::ParseAssign() {
  Stmt s;
  ParseBinding(s);
  const Token& t = Peek();
  if (IsKeyword(t.kind)) {
    ErrorAt(t, DiagId::ParseBadBinding, AsciiLower(t.text));
    return s;
  }
  bool is_call = t.kind == TokenKind::Identifier &&
                 (Peek(1).kind == TokenKind::LParen || (AtLineEnd(1) && FindCommand(t.text)));
  if (is_call) {
    Stmt call = ParseCall();
    call.binding = std::move(s.binding);
    call.binding_range = s.binding_range;
    call.range = SourceRange::Join(s.binding_range, call.range);
    return call;
  }
  s.expr = ParseExpr();
  if (!s.expr) return s;
  s.kind = StmtKind::Assign;
  s.range = SourceRange::Join(s.range, s.expr->range);
  return s;
}

// call = name [ "(" [ arg_list ] ")" ] | "break" [ break_args ] ;
Stmt Parser::ParseCall() {
  Stmt s;
  const Token& name = Advance();
  s.callee = AsciiLower(name.text);
  s.callee_range = s.range = name.range;
  if (!At(TokenKind::LParen)) {
    s.kind = StmtKind::Command;
    NoteNearCloser(s);
    return s;
  }
  s.has_parens = true;
  bool raw = Peek(1).kind == TokenKind::Text;
  if (!(raw ? ParseBreakArgs(s) : ParseArgList(s))) return s;
  if (!At(TokenKind::RParen)) {
    ErrorAt(Peek(), DiagId::ParseExpected, raw ? "`)`" : "`,` or `)`", Describe(Peek()));
    return s;
  }
  s.range = SourceRange::Join(s.range, Advance().range);
  s.kind = StmtKind::Command;
  return s;
}

// break_args = "(" raw_text ")" ;
bool Parser::ParseBreakArgs(Stmt& s) {
  Advance();
  const Token& text = Advance();
  if (text.text.empty()) return true;
  Arg arg;
  arg.range = text.range;
  arg.text = AsciiLower(text.text);
  s.args.push_back(std::move(arg));
  return true;
}

// arg_list = arg { "," arg } ;
bool Parser::ParseArgList(Stmt& s) {
  Advance();
  if (At(TokenKind::RParen)) return true;
  do {
    if (s.args.size() >= limits::kMaxArguments) {
      ErrorAt(Peek(), DiagId::ParseTooManyArguments, limits::kMaxArguments);
      return false;
    }
    Arg arg;
    if (!ParseArg(arg)) return false;
    s.args.push_back(std::move(arg));
  } while (Match(TokenKind::Comma));
  return true;
}

// arg = [ name "=" ] expr ;
bool Parser::ParseArg(Arg& arg) {
  if (At(TokenKind::Identifier) && Peek(1).kind == TokenKind::Assign) {
    const Token& key = Advance();
    arg.key = AsciiLower(key.text);
    arg.key_range = key.range;
    Advance();
  }
  arg.value = ParseExpr();
  if (!arg.value) return false;
  arg.range = SourceRange::Join(arg.key_range, arg.value->range);
  return true;
}

// cond = "(" expr ")" ;
ExprPtr Parser::ParseCond() {
  if (!At(TokenKind::LParen)) {
    ErrorAt(Peek(), DiagId::ParseExpected, "`(` before the condition", Describe(Peek()));
    return nullptr;
  }
  Advance();
  ExprPtr e = ParseExpr();
  if (!e) return nullptr;
  if (!At(TokenKind::RParen)) {
    ErrorAt(Peek(), DiagId::ParseExpected, "`)` after the condition", Describe(Peek()));
    return nullptr;
  }
  Advance();
  return e;
}

// expr = sum [ comp_op sum ] ;
ExprPtr Parser::ParseExpr() {
  ExprPtr lhs = ParseSum();
  if (!lhs) return nullptr;
  std::optional<BinOp> op = ParseCompOp();
  if (!op) return lhs;
  ExprPtr rhs = ParseSum();
  if (!rhs) return nullptr;
  return MakeBinary(*op, std::move(lhs), std::move(rhs));
}

// comp_op = "<" | "<=" | "==" | "!=" | ">=" | "=>" | ">" ;
std::optional<BinOp> Parser::ParseCompOp() {
  std::optional<BinOp> op;
  switch (Peek().kind) {
    case TokenKind::Less:
      op = BinOp::Lt;
      break;
    case TokenKind::LessEq:
      op = BinOp::Le;
      break;
    case TokenKind::EqEq:
      op = BinOp::Eq;
      break;
    case TokenKind::NotEq:
      op = BinOp::Ne;
      break;
    case TokenKind::GreaterEq:
      op = BinOp::Ge;
      break;
    case TokenKind::Greater:
      op = BinOp::Gt;
      break;
    default:
      return std::nullopt;
  }
  Advance();
  return op;
}

// sum = term { ( "+" | "-" ) term } ;
ExprPtr Parser::ParseSum() {
  ExprPtr lhs = ParseTerm();
  while (lhs && (At(TokenKind::Plus) || At(TokenKind::Minus))) {
    BinOp op = Advance().kind == TokenKind::Plus ? BinOp::Add : BinOp::Sub;
    ExprPtr rhs = ParseTerm();
    if (!rhs) return nullptr;
    lhs = MakeBinary(op, std::move(lhs), std::move(rhs));
  }
  return lhs;
}

// term = unary { ( "*" | "/" ) unary } ;
ExprPtr Parser::ParseTerm() {
  ExprPtr lhs = ParseUnary();
  while (lhs && (At(TokenKind::Star) || At(TokenKind::Slash))) {
    BinOp op = Advance().kind == TokenKind::Star ? BinOp::Mul : BinOp::Div;
    ExprPtr rhs = ParseUnary();
    if (!rhs) return nullptr;
    lhs = MakeBinary(op, std::move(lhs), std::move(rhs));
  }
  return lhs;
}

// Counts expression nesting (unary operators and parentheses) for the
// duration of one recursive call.
class DepthGuard {
 public:
  explicit DepthGuard(int& depth) : depth_(depth) { ++depth_; }
  ~DepthGuard() { --depth_; }
  DepthGuard(const DepthGuard&) = delete;
  DepthGuard& operator=(const DepthGuard&) = delete;

 private:
  int& depth_;
};

// unary = "-" unary | primary ;
ExprPtr Parser::ParseUnary() {
  if (!At(TokenKind::Minus)) return ParsePrimary();
  DepthGuard guard(expr_depth_);
  if (expr_depth_ > limits::kMaxExprDepth) {
    ErrorAt(Peek(), DiagId::ParseNestingTooDeep, limits::kMaxExprDepth);
    return nullptr;
  }
  SourceRange minus = Advance().range;
  ExprPtr operand = ParseUnary();
  if (!operand) return nullptr;
  auto e = MakeExpr(ExprKind::Unary, SourceRange::Join(minus, operand->range));
  e->op = BinOp::Sub;
  e->lhs = std::move(operand);
  return e;
}

// primary = number | name [ "." field ] | "(" expr ")" ;
ExprPtr Parser::ParsePrimary() {
  const Token& t = Peek();
  if (t.kind == TokenKind::Number) {
    auto e = MakeExpr(ExprKind::Number, Advance().range);
    e->number = t.number;
    return e;
  }
  if (t.kind == TokenKind::Identifier) return ParseNameExpr();
  if (t.kind != TokenKind::LParen) {
    ErrorAt(t, DiagId::ParseExpectedExpression, Describe(t));
    return nullptr;
  }
  DepthGuard guard(expr_depth_);
  if (expr_depth_ > limits::kMaxExprDepth) {
    ErrorAt(t, DiagId::ParseNestingTooDeep, limits::kMaxExprDepth);
    return nullptr;
  }
  SourceRange open = Advance().range;
  ExprPtr inner = ParseExpr();
  if (!inner) return nullptr;
  if (!At(TokenKind::RParen)) {
    ErrorAt(Peek(), DiagId::ParseExpected, "`)`", Describe(Peek()));
    return nullptr;
  }
  inner->range = SourceRange::Join(open, Advance().range);
  return inner;
}

ExprPtr Parser::ParseNameExpr() {
  const Token& name = Advance();
  auto e = MakeExpr(ExprKind::Name, name.range);
  e->name = AsciiLower(name.text);
  if (!Match(TokenKind::Dot)) return e;
  if (!ParseField(*e)) return nullptr;
  return e;
}

// field = "status" | "ok" | "x" | "y" | "h" | "value" | "dist" ;
bool Parser::ParseField(Expr& e) {
  const Token& t = Peek();
  std::string field = t.kind == TokenKind::Identifier ? AsciiLower(t.text) : std::string();
  if (FieldByName(field)) {
    e.kind = ExprKind::Field;
    e.field = std::move(field);
    e.range = SourceRange::Join(e.range, Advance().range);
    return true;
  }
  ErrorAt(t, DiagId::ParseExpected, FieldNameList(), Describe(t));
  return false;
}

}  // namespace

std::span<const std::string_view> VariableFields() {
  return kFieldNames;
}

// Lexer and parser diagnostics are collected apart and handed on in source
// order, so a file's errors read top to bottom.
Ast Parse(const SourceManager& sm, FileId file, DiagnosticEngine& diags) {
  DiagnosticEngine local;
  Ast ast = Parser(sm, file, local).ParseFile();
  // In file order; Absorb keeps the counts of what the cap left out.
  local.SortByOffset();
  diags.Absorb(std::move(local));
  return ast;
}

}  // namespace ilmr
