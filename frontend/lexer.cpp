// The ILMR lexer (see lexer.h). It walks the file one line at a time: a line
// too long, or holding a NUL byte, is one Error token; otherwise the line is
// cut into tokens by LexLine. Productions quoted here are the lexical rules of
// grammar/ilmr.ebnf.
#include "frontend/lexer.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <string>

#include "grammar/ascii.h"
#include "grammar/limits.h"

namespace ilmr {
namespace {

// The TOKEN rows' spellings in TokenKind order; the `+1` per row counts them.
constexpr std::array<std::string_view, 0
#define TOKEN(name, spelling) +1
#include "frontend/tokens.def"
                     >
    kTokenNames = {
#define TOKEN(name, spelling) spelling,
#include "frontend/tokens.def"
};

struct KeywordRow {
  std::string_view word;
  TokenKind kind;
};

constexpr KeywordRow kKeywords[] = {
#define TOKEN(name, spelling)
#define KEYWORD(name, word) {word, TokenKind::name},
#include "frontend/tokens.def"
};

bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}
// letter = ? an ASCII letter a-z or A-Z ? ;
bool IsLetter(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
}
// digit = "0" | "1" | "2" | "3" | "4" | "5" | "6" | "7" | "8" | "9" ;
bool IsDigit(char c) {
  return c >= '0' && c <= '9';
}
bool IsWordChar(char c) {
  return IsLetter(c) || IsDigit(c) || c == '_';
}

// A character as a message shows it: itself when printable, else `\xNN`.
std::string Printable(char c) {
  auto u = static_cast<unsigned char>(c);
  if (u >= 0x20 && u < 0x7f) return std::string(1, c);
  static constexpr char kHex[] = "0123456789abcdef";
  return std::string("\\x") + kHex[u >> 4] + kHex[u & 15];
}

// Bytes of the well-formed UTF-8 sequence that `s` starts with; 1 for
// ASCII or a malformed sequence.
uint32_t Utf8Length(std::string_view s) {
  auto lead = static_cast<unsigned char>(s[0]);
  uint32_t n = lead >= 0xF0 && lead < 0xF8 ? 4 : lead >= 0xE0 ? 3 : lead >= 0xC2 ? 2 : 1;
  if (lead < 0x80 || n > s.size()) return 1;
  for (uint32_t k = 1; k < n; ++k) {
    if ((static_cast<unsigned char>(s[k]) & 0xC0) != 0x80) return 1;
  }
  return n;
}

// A long literal as a message quotes it: its first and last digits.
std::string Abbreviated(std::string_view s) {
  if (s.size() <= 24) return std::string(s);
  return std::string(s.substr(0, 10)) + "…" + std::string(s.substr(s.size() - 10)) + " (" +
         std::to_string(s.size()) + " characters)";
}

class Lexer {
 public:
  Lexer(const SourceManager& sm, FileId file, DiagnosticEngine& diags)
      : file_(file), text_(sm.File(file).Text()), diags_(diags) {}

  std::vector<Token> Run();

 private:
  void LexLine(uint32_t begin, uint32_t end);
  bool LineIsBlank(uint32_t begin, uint32_t end) const;
  bool CheckLineWhole(uint32_t begin, uint32_t end);
  uint32_t LexToken(uint32_t i, uint32_t end);
  uint32_t LexWord(uint32_t i, uint32_t end);
  uint32_t LexNumber(uint32_t i, uint32_t end);
  uint32_t LexOperator(uint32_t i, uint32_t end);
  uint32_t LexRawText(uint32_t i, uint32_t end);
  void ErrorRest(uint32_t i, uint32_t end);
  void Push(TokenKind kind, uint32_t begin, uint32_t end, double number = 0);

  FileId file_;
  std::string_view text_;
  DiagnosticEngine& diags_;
  std::vector<Token> tokens_;
  // Set once the current line has had its one lexical diagnostic.
  bool line_failed_ = false;
};

std::vector<Token> Lexer::Run() {
  if (text_.size() > limits::kMaxSourceBytes) {
    diags_.Emit(DiagId::LexFileTooLarge, {file_, 0, 0}, text_.size(), limits::kMaxSourceBytes);
    Push(TokenKind::Eof, 0, 0);
    return std::move(tokens_);
  }
  uint32_t size = static_cast<uint32_t>(text_.size());
  uint32_t begin = 0;
  // Lines end at `\n`, `\r\n` or a lone `\r` (grammar/source.h).
  while (begin < size) {
    size_t nl = text_.find_first_of("\r\n", begin);
    uint32_t end = nl == std::string_view::npos ? size : static_cast<uint32_t>(nl);
    LexLine(begin, end);
    begin = end + static_cast<uint32_t>(std::max<size_t>(1, LineEndLength(text_, end)));
  }
  Push(TokenKind::Eof, size, size);
  return std::move(tokens_);
}

void Lexer::Push(TokenKind kind, uint32_t begin, uint32_t end, double number) {
  tokens_.push_back({kind, {file_, begin, end}, text_.substr(begin, end - begin), number});
}

// blank_line = ? a line of only spaces, tabs, CR, FF or VT ? ;
bool Lexer::LineIsBlank(uint32_t begin, uint32_t end) const {
  for (uint32_t i = begin; i < end; ++i) {
    if (!IsSpace(text_[i])) return false;
  }
  return true;
}

// The checks on a line as a whole: its length and NUL bytes. On failure the
// line becomes one Error token.
bool Lexer::CheckLineWhole(uint32_t begin, uint32_t end) {
  if (end - begin > limits::kMaxLineBytes) {
    diags_.Emit(DiagId::LexLineTooLong, {file_, begin, end}, end - begin, limits::kMaxLineBytes);
    Push(TokenKind::Error, begin, end);
    return false;
  }
  size_t nul = text_.substr(begin, end - begin).find('\0');
  if (nul != std::string_view::npos) {
    uint32_t at = begin + static_cast<uint32_t>(nul);
    diags_.Emit(DiagId::LexNulByte, {file_, at, at + 1});
    Push(TokenKind::Error, begin, end);
    return false;
  }
  return true;
}

// line = blank_line | { token } [ comment ] NL ;
void Lexer::LexLine(uint32_t begin, uint32_t end) {
  if (LineIsBlank(begin, end)) {
    Push(TokenKind::BlankLine, begin, end);
    return;
  }
  line_failed_ = false;
  if (CheckLineWhole(begin, end)) {
    uint32_t i = begin;
    while (i < end && !line_failed_) {
      if (IsSpace(text_[i])) {
        ++i;
      } else if (text_[i] == '/' && i + 1 < end && text_[i + 1] == '/') {
        // comment = "//" { ? any character but newline ? } ;
        break;
      } else {
        i = LexToken(i, end);
      }
    }
  }
  Push(TokenKind::Newline, end, end);
}

// token = name | number | operator ;
uint32_t Lexer::LexToken(uint32_t i, uint32_t end) {
  char c = text_[i];
  if (IsLetter(c)) return LexWord(i, end);
  if (IsDigit(c) || (c == '.' && i + 1 < end && IsDigit(text_[i + 1]))) return LexNumber(i, end);
  return LexOperator(i, end);
}

// Records the line's lexical error as one Error token up to the line's end.
void Lexer::ErrorRest(uint32_t i, uint32_t end) {
  Push(TokenKind::Error, i, end);
  line_failed_ = true;
}

// name = letter { letter | digit | "_" } ;
uint32_t Lexer::LexWord(uint32_t i, uint32_t end) {
  uint32_t j = i;
  while (j < end && IsWordChar(text_[j])) ++j;
  std::string_view word = text_.substr(i, j - i);
  Push(KeywordKind(word), i, j);
  if (!EqualsIgnoreCase(word, "break")) return j;
  uint32_t k = j;
  while (k < end && IsSpace(text_[k])) ++k;
  return k < end && text_[k] == '(' ? LexRawText(k, end) : j;
}

// raw_text = { ? any character ? } ;  (up to the last `)` before a comment)
uint32_t Lexer::LexRawText(uint32_t open, uint32_t end) {
  Push(TokenKind::LParen, open, open + 1);
  std::string_view rest = text_.substr(open + 1, end - open - 1);
  size_t comment = rest.find("//");
  if (comment != std::string_view::npos) rest = rest.substr(0, comment);
  size_t close = rest.rfind(')');
  std::string_view raw = close == std::string_view::npos ? rest : rest.substr(0, close);
  uint32_t b = open + 1;
  uint32_t e = b + static_cast<uint32_t>(raw.size());
  uint32_t after = e;
  while (b < e && IsSpace(text_[b])) ++b;
  while (e > b && IsSpace(text_[e - 1])) --e;
  Push(TokenKind::Text, b, e);
  if (close == std::string_view::npos) return after;
  Push(TokenKind::RParen, after, after + 1);
  return after + 1;
}

// number = digit { digit } [ "." digit { digit } ] | "." digit { digit } ;
uint32_t Lexer::LexNumber(uint32_t i, uint32_t end) {
  uint32_t j = i;
  while (j < end && IsDigit(text_[j])) ++j;
  if (j < end && text_[j] == '.' && j + 1 < end && IsDigit(text_[j + 1])) {
    ++j;
    while (j < end && IsDigit(text_[j])) ++j;
  }
  if (j < end && (IsWordChar(text_[j]) || text_[j] == '.')) {
    uint32_t k = j;
    while (k < end && (IsWordChar(text_[k]) || text_[k] == '.')) ++k;
    diags_.Emit(DiagId::LexBadNumber, {file_, i, k}, text_.substr(i, k - i));
    ErrorRest(i, end);
    return end;
  }
  // Too large for a double (or so small it would silently become 0): an
  // error at the literal, never an infinite or zero constant.
  double value = 0;
  auto [ptr, ec] = std::from_chars(text_.data() + i, text_.data() + j, value);
  if (ec != std::errc() || ptr != text_.data() + j || !std::isfinite(value)) {
    diags_.Emit(DiagId::LexNumberOutOfRange, {file_, i, j}, Abbreviated(text_.substr(i, j - i)));
    ErrorRest(i, end);
    return end;
  }
  Push(TokenKind::Number, i, j, value);
  return j;
}

struct OperatorRow {
  std::string_view spelling;
  TokenKind kind;
};

// Longest first: two-character operators before their one-character prefixes.
constexpr OperatorRow kOperators[] = {
    {"<=", TokenKind::LessEq}, {">=", TokenKind::GreaterEq}, {"=>", TokenKind::GreaterEq},
    {"==", TokenKind::EqEq},   {"!=", TokenKind::NotEq},     {"(", TokenKind::LParen},
    {")", TokenKind::RParen},  {",", TokenKind::Comma},      {":", TokenKind::Colon},
    {".", TokenKind::Dot},     {"=", TokenKind::Assign},     {"+", TokenKind::Plus},
    {"-", TokenKind::Minus},   {"*", TokenKind::Star},       {"/", TokenKind::Slash},
    {"<", TokenKind::Less},    {">", TokenKind::Greater},
};

// operator = "(" | ")" | "," | ":" | "." | "=" | "+" | "-" | "*" | "/" | "<" | "<=" | ">" | ...
uint32_t Lexer::LexOperator(uint32_t i, uint32_t end) {
  std::string_view rest = text_.substr(i, end - i);
  for (const auto& op : kOperators) {
    if (rest.substr(0, op.spelling.size()) == op.spelling) {
      uint32_t j = i + static_cast<uint32_t>(op.spelling.size());
      Push(op.kind, i, j);
      return j;
    }
  }
  // A multi-byte UTF-8 character is covered whole, so editors underline it
  // (and never split it); the message shows its first byte escaped.
  diags_.Emit(DiagId::LexUnexpectedChar, {file_, i, i + Utf8Length(text_.substr(i, end - i))},
              Printable(text_[i]));
  ErrorRest(i, end);
  return end;
}

}  // namespace

std::string_view TokenName(TokenKind kind) {
  auto i = static_cast<size_t>(kind);
  return i < kTokenNames.size() ? kTokenNames[i] : "token";
}

TokenKind KeywordKind(std::string_view word) {
  for (const auto& k : kKeywords) {
    if (EqualsIgnoreCase(k.word, word)) return k.kind;
  }
  return TokenKind::Identifier;
}

std::vector<Token> Lex(const SourceManager& sm, FileId file, DiagnosticEngine& diags) {
  return Lexer(sm, file, diags).Run();
}

}  // namespace ilmr
