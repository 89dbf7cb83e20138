// The lexer: tokens and their ranges, blank lines against comment-only
// lines, `=>`, break's raw text, case-insensitive keywords, lexical errors.
#include <gtest/gtest.h>

#include "grammar/limits.h"
#include "parse_helpers.h"

namespace ilmr {
namespace {

using K = TokenKind;

struct Lexed {
  SourceManager sm;
  DiagnosticEngine diags;
  std::vector<Token> tokens;
};

std::unique_ptr<Lexed> LexText(std::string text) {
  auto l = std::make_unique<Lexed>();
  FileId f = l->sm.Add("lex.ilmr", std::move(text));
  l->tokens = Lex(l->sm, f, l->diags);
  return l;
}

std::vector<K> Kinds(const std::vector<Token>& tokens) {
  std::vector<K> out;
  for (const auto& t : tokens) out.push_back(t.kind);
  return out;
}

TEST(Lexer, CommandLine) {
  auto l = LexText("turn(d=90,c=0.2)\n");
  EXPECT_EQ(Kinds(l->tokens),
            (std::vector<K>{K::Identifier, K::LParen, K::Identifier, K::Assign, K::Number, K::Comma,
                            K::Identifier, K::Assign, K::Number, K::RParen, K::Newline, K::Eof}));
  EXPECT_EQ(l->tokens[0].text, "turn");
  EXPECT_DOUBLE_EQ(l->tokens[4].number, 90);
  EXPECT_DOUBLE_EQ(l->tokens[8].number, 0.2);
  EXPECT_EQ(l->tokens[8].range.begin, 12u);
  EXPECT_EQ(l->tokens[8].range.end, 15u);
  EXPECT_FALSE(l->diags.HasErrors());
}

TEST(Lexer, BlankLineIsNotCommentLine) {
  auto l = LexText("a\n   \n// only a comment\n\t\nb // trailing\n");
  EXPECT_EQ(Kinds(l->tokens), (std::vector<K>{K::Identifier, K::Newline, K::BlankLine, K::Newline,
                                              K::BlankLine, K::Identifier, K::Newline, K::Eof}));
}

TEST(Lexer, EachBlankLineIsOneTokenAndLastLineNeedsNoNewline) {
  auto l = LexText("a\n\n\n\nb");
  EXPECT_EQ(Kinds(l->tokens), (std::vector<K>{K::Identifier, K::Newline, K::BlankLine, K::BlankLine,
                                              K::BlankLine, K::Identifier, K::Newline, K::Eof}));
}

TEST(Lexer, CrlfLinesAreOrdinaryLines) {
  auto l = LexText("a\r\n\r\nb\r\n");
  EXPECT_EQ(Kinds(l->tokens), (std::vector<K>{K::Identifier, K::Newline, K::BlankLine,
                                              K::Identifier, K::Newline, K::Eof}));
  EXPECT_FALSE(l->diags.HasErrors());
}

TEST(Lexer, ComparisonOperatorsAndSeedSpellingOfGreaterEq) {
  auto l = LexText("a < b <= c > d >= e => f == g != h = i\n");
  std::vector<K> ops;
  for (const auto& t : l->tokens) {
    if (t.kind != K::Identifier && t.kind != K::Newline && t.kind != K::Eof) ops.push_back(t.kind);
  }
  EXPECT_EQ(ops, (std::vector<K>{K::Less, K::LessEq, K::Greater, K::GreaterEq, K::GreaterEq,
                                 K::EqEq, K::NotEq, K::Assign}));
}

TEST(Lexer, ArithmeticAndCommentStartAreDistinct) {
  auto l = LexText("x = a / b * -c + d // e / f\n");
  EXPECT_EQ(Kinds(l->tokens), (std::vector<K>{K::Identifier, K::Assign, K::Identifier, K::Slash,
                                              K::Identifier, K::Star, K::Minus, K::Identifier,
                                              K::Plus, K::Identifier, K::Newline, K::Eof}));
}

TEST(Lexer, KeywordsAnyCase) {
  auto l = LexText("If WHILE endWhile EndIf Check CHECKEND Priority iffy\n");
  EXPECT_EQ(Kinds(l->tokens),
            (std::vector<K>{K::KwIf, K::KwWhile, K::KwEndwhile, K::KwEndif, K::KwCheck,
                            K::KwCheckend, K::KwPriority, K::Identifier, K::Newline, K::Eof}));
  EXPECT_EQ(KeywordKind("ENDIF"), K::KwEndif);
  EXPECT_EQ(KeywordKind("turn"), K::Identifier);
}

TEST(Lexer, NamesWithDigitsAndUnderscores) {
  auto l = LexText("Go_Charger path_1 x1\n");
  ASSERT_EQ(l->tokens.size(), 5u);
  EXPECT_EQ(l->tokens[0].text, "Go_Charger");
  EXPECT_EQ(l->tokens[1].text, "path_1");
  EXPECT_EQ(l->tokens[2].text, "x1");
}

TEST(Lexer, NumbersWithLeadingDotAndFieldDot) {
  auto l = LexText(".5 12 0.25 door.x\n");
  EXPECT_EQ(Kinds(l->tokens), (std::vector<K>{K::Number, K::Number, K::Number, K::Identifier,
                                              K::Dot, K::Identifier, K::Newline, K::Eof}));
  EXPECT_DOUBLE_EQ(l->tokens[0].number, 0.5);
  EXPECT_DOUBLE_EQ(l->tokens[1].number, 12);
  EXPECT_DOUBLE_EQ(l->tokens[2].number, 0.25);
}

TEST(Lexer, BreakRawTextRunsToLastParen) {
  auto l = LexText("break(turn(d=) // a comment (with parens)\n");
  EXPECT_EQ(Kinds(l->tokens),
            (std::vector<K>{K::Identifier, K::LParen, K::Text, K::RParen, K::Newline, K::Eof}));
  EXPECT_EQ(l->tokens[2].text, "turn(d=");
  EXPECT_EQ(l->tokens[3].range.begin, 13u);
}

TEST(Lexer, BreakRawTextIsTrimmedAndBareBreakIsAName) {
  auto l = LexText("Break(  Followwall  )\nbreak\n");
  EXPECT_EQ(l->tokens[2].kind, K::Text);
  EXPECT_EQ(l->tokens[2].text, "Followwall");
  EXPECT_EQ(l->tokens[5].kind, K::Identifier);
  EXPECT_EQ(l->tokens[6].kind, K::Newline);
}

TEST(Lexer, BreakWithoutCloseParenHasNoRParen) {
  auto l = LexText("break(foo\n");
  EXPECT_EQ(Kinds(l->tokens),
            (std::vector<K>{K::Identifier, K::LParen, K::Text, K::Newline, K::Eof}));
  EXPECT_EQ(l->tokens[2].text, "foo");
}

TEST(Lexer, UnexpectedCharIsOneErrorForTheLine) {
  auto l = LexText("goahead(1) # $ %\nturn(left)\n");
  ASSERT_EQ(l->diags.All().size(), 1u);
  EXPECT_EQ(l->diags.All()[0].id, DiagId::LexUnexpectedChar);
  EXPECT_EQ(l->sm.Begin(l->diags.All()[0].range).col, 12u);
  EXPECT_NE(l->diags.All()[0].message.find("`#`"), std::string::npos);
  // The rest of the line is one Error token; the next line lexes normally.
  auto kinds = Kinds(l->tokens);
  EXPECT_EQ(std::count(kinds.begin(), kinds.end(), K::Error), 1);
  EXPECT_EQ(kinds.back(), K::Eof);
  EXPECT_EQ(std::count(kinds.begin(), kinds.end(), K::Newline), 2);
}

TEST(Lexer, NonAsciiByteIsShownEscaped) {
  auto l = LexText("goahead(1) \xc3\xa4\n");
  ASSERT_EQ(l->diags.All().size(), 1u);
  EXPECT_NE(l->diags.All()[0].message.find("\\xc3"), std::string::npos);
  // The range covers the whole character (what editors underline).
  EXPECT_EQ(l->sm.Text(l->diags.All()[0].range), "\xc3\xa4");
  auto emoji = LexText("goahead(1) \xf0\x9f\xa4\x96x\n");
  EXPECT_EQ(emoji->sm.Text(emoji->diags.All()[0].range), "\xf0\x9f\xa4\x96");
  auto broken = LexText("goahead(1) \xf0\x9f\n");
  EXPECT_EQ(broken->sm.Text(broken->diags.All()[0].range), "\xf0");
}

TEST(Lexer, BadNumbers) {
  for (std::string bad : {"1.2.3", "3m", "12.", "4_2"}) {
    auto l = LexText("goahead(" + bad + ")\n");
    ASSERT_EQ(l->diags.All().size(), 1u) << bad;
    EXPECT_EQ(l->diags.All()[0].id, DiagId::LexBadNumber) << bad;
    EXPECT_EQ(l->sm.Text(l->diags.All()[0].range), bad);
  }
}

TEST(Lexer, NulByte) {
  std::string text = "goahead(1)\nturn(";
  text += '\0';
  text += ")\nstop\n";
  auto l = LexText(text);
  ASSERT_EQ(l->diags.All().size(), 1u);
  EXPECT_EQ(l->diags.All()[0].id, DiagId::LexNulByte);
  EXPECT_EQ(l->sm.Begin(l->diags.All()[0].range).line, 2u);
  EXPECT_EQ(l->sm.Begin(l->diags.All()[0].range).col, 6u);
}

TEST(Lexer, LineLengthAtAndPastTheLimit) {
  // A name, not a number: 4092 digits would overflow a double.
  std::string at = "x = " + std::string(limits::kMaxLineBytes - 4, 'a') + "\n";
  ASSERT_EQ(at.size(), limits::kMaxLineBytes + 1);
  EXPECT_FALSE(LexText(at)->diags.HasErrors());
  std::string past = "x = " + std::string(limits::kMaxLineBytes - 3, 'a') + "\n";
  auto l = LexText(past);
  ASSERT_EQ(l->diags.All().size(), 1u);
  EXPECT_EQ(l->diags.All()[0].id, DiagId::LexLineTooLong);
}

TEST(Lexer, FileSizeAtAndPastTheLimit) {
  auto at = LexText(std::string(limits::kMaxSourceBytes, ' '));
  EXPECT_FALSE(at->diags.HasErrors());
  EXPECT_EQ(Kinds(at->tokens), (std::vector<K>{K::BlankLine, K::Eof}));
  auto past = LexText(std::string(limits::kMaxSourceBytes + 1, ' '));
  ASSERT_EQ(past->diags.All().size(), 1u);
  EXPECT_EQ(past->diags.All()[0].id, DiagId::LexFileTooLarge);
  EXPECT_EQ(Kinds(past->tokens), std::vector<K>{K::Eof});
}

TEST(Lexer, TokenNamesComeFromTheTable) {
  EXPECT_EQ(TokenName(K::Newline), "end of line");
  EXPECT_EQ(TokenName(K::RParen), "`)`");
  EXPECT_EQ(TokenName(K::KwEndwhile), "endwhile");
}

}  // namespace
}  // namespace ilmr
