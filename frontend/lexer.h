// The ILMR lexer: source text to tokens, line by line. ILMR is line-oriented
// (one statement per line) and an empty line is significant (it separates
// concurrent blocks), so the lexer emits a Newline after every non-blank line
// and a BlankLine for every line holding only whitespace; a comment-only line
// yields just its Newline. Keywords match case-insensitively. The raw text of
// `break(...)` runs to the last `)` of the line and becomes one Text token.
// A line with a lexical error gets one diagnostic and one Error token covering
// the rest of the line, so the parser can resynchronise at the next line.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "grammar/diagnostics.h"
#include "grammar/source.h"

namespace ilmr {

enum class TokenKind : uint8_t {
#define TOKEN(name, spelling) name,
#include "frontend/tokens.def"
};

struct Token {
  TokenKind kind = TokenKind::Eof;
  SourceRange range;
  // The token's source text (a view into the SourceManager's file); for Text
  // the trimmed raw text between the parentheses.
  std::string_view text;
  // The value of a Number token.
  double number = 0;
};

// The spelling used in messages: "end of line", "`(`", "name".
std::string_view TokenName(TokenKind kind);
// The keyword for `word` (any case), or Identifier when it is not reserved.
TokenKind KeywordKind(std::string_view word);

// Lexes the whole file. The result always ends with exactly one Eof token.
std::vector<Token> Lex(const SourceManager& sm, FileId file, DiagnosticEngine& diags);

}  // namespace ilmr
