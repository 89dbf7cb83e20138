// The grammar examples: every grammar/examples/valid file parses without a
// diagnostic; every grammar/examples/invalid/parse_*.ilmr file yields exactly
// the diagnostic its first line expects (`// expect error [Id] line N`).
#include <gtest/gtest.h>

#include <regex>
#include <set>

#include "grammar/command_catalog.h"
#include "parse_helpers.h"

namespace ilmr {
namespace {

using test::IlmrFiles;
using test::ParseText;
using test::ReadText;
using test::SourceDir;

const std::filesystem::path kValid = SourceDir() / "grammar/examples/valid";
const std::filesystem::path kInvalid = SourceDir() / "grammar/examples/invalid";

TEST(Examples, ValidFilesParseCleanly) {
  auto files = IlmrFiles(kValid);
  ASSERT_GE(files.size(), 30u);
  for (const auto& f : files) {
    auto p = ParseText(ReadText(f), f.filename().string());
    EXPECT_TRUE(p->diags.All().empty()) << f.filename() << ": " << testing::PrintToString(p->Ids());
    EXPECT_FALSE(p->ast.main.blocks.empty() && p->ast.skills.empty()) << f.filename();
  }
}

// Collects the callees and statement kinds used anywhere in a level.
void Collect(const Level& level, std::set<std::string>& used) {
  for (const auto& b : level.blocks) {
    for (const auto& s : b.stmts) {
      if (s.kind == StmtKind::Command) used.insert(s.callee);
      if (s.kind == StmtKind::If) used.insert("if");
      if (s.kind == StmtKind::While) used.insert("while");
      if (s.kind == StmtKind::Check) used.insert({"check", "checkend"});
      if (s.body) Collect(*s.body, used);
    }
  }
}

TEST(Examples, EveryCatalogCommandHasAValidExample) {
  std::set<std::string> used;
  for (const auto& f : IlmrFiles(kValid)) {
    auto p = ParseText(ReadText(f));
    Collect(p->ast.main, used);
    for (const auto& s : p->ast.skills) Collect(s.body, used);
  }
  for (const auto& c : Catalog()) {
    EXPECT_TRUE(used.count(std::string(c.name))) << "no example calls " << c.name;
    EXPECT_TRUE(std::filesystem::exists(kValid / ("cmd_" + std::string(c.name) + ".ilmr")) ||
                c.id == CommandId::Checkend)
        << "no cmd_" << c.name << ".ilmr";
  }
}

struct Expectation {
  std::string id;
  uint32_t line = 0;
};

std::optional<Expectation> ReadExpectation(const std::string& text) {
  static const std::regex re(R"(^// expect error \[(\w+)\] line (\d+))");
  std::smatch m;
  if (!std::regex_search(text, m, re)) return std::nullopt;
  return Expectation{m[1].str(), static_cast<uint32_t>(std::stoul(m[2].str()))};
}

TEST(Examples, InvalidFilesGiveTheirExpectedDiagnostic) {
  auto files = IlmrFiles(kInvalid, "parse_");
  ASSERT_GE(files.size(), 13u);
  for (const auto& f : files) {
    std::string text = ReadText(f);
    auto expect = ReadExpectation(text);
    ASSERT_TRUE(expect) << f.filename() << " has no `// expect error [Id] line N` first line";
    ASSERT_TRUE(DiagIdFromName(expect->id)) << f.filename() << ": unknown id " << expect->id;
    auto p = ParseText(text, f.filename().string());
    EXPECT_EQ(p->Ids(), std::vector<std::string>{expect->id + "@" + std::to_string(expect->line)})
        << f.filename();
  }
}

TEST(Examples, EveryParseAndLexErrorHasAnInvalidExample) {
  std::set<std::string> covered;
  for (const auto& f : IlmrFiles(kInvalid, "parse_")) {
    if (auto e = ReadExpectation(ReadText(f))) covered.insert(e->id);
  }
  // Errors that need bytes a text file should not carry are generated in
  // lexer_test.cpp and robustness_test.cpp instead.
  const std::set<std::string> generated = {"LexNulByte", "LexLineTooLong", "LexFileTooLarge"};
  for (size_t i = 0; i < static_cast<size_t>(DiagId::kCount); ++i) {
    const DiagInfo& info = Info(static_cast<DiagId>(i));
    std::string name(info.name);
    bool syntax = name.rfind("Parse", 0) == 0 || name.rfind("Lex", 0) == 0;
    if (!syntax || info.severity != Severity::Error || generated.count(name)) continue;
    EXPECT_TRUE(covered.count(name)) << "no invalid/parse_*.ilmr expects " << name;
  }
}

TEST(Examples, TenMistakesTenDiagnostics) {
  const char* text =
      "goahead(1) turn(left)\n"  // 1 trailing tokens
      "x = 3 + * 2\n"            // 2 bad expression
      "turn(d=90 c=1)\n"         // 3 missing comma
      "priority = low\n"         // 4 bad priority
      "endwhile\n"               // 5 stray closer
      "speed(0.3) $\n"           // 6 unexpected character
      "goahead(1.2.3)\n"         // 7 bad number
      "y = if(a)\n"              // 8 bad binding (the if still opens)
      "endif\n"                  // closes it: no diagnostic
      "Skill1(3):\n"             // 10 bad skill header
      "gotoxy(door.q)\n"         // 11 unknown field
      "\n"
      "while(a\n"  // 13 missing `)`
      "endwhile\n";
  auto p = ParseText(text);
  EXPECT_EQ(p->Ids(), (std::vector<std::string>{
                          "ParseTrailingTokens@1", "ParseExpectedExpression@2", "ParseExpected@3",
                          "ParseBadPriority@4", "ParseUnmatchedClose@5", "LexUnexpectedChar@6",
                          "LexBadNumber@7", "ParseBadBinding@8", "ParseBadSkillHeader@10",
                          "ParseExpected@11", "ParseExpected@13"}));
  // The tree still holds every line: the task's 8 statements, the skill's 2.
  ASSERT_EQ(p->ast.skills.size(), 1u);
  EXPECT_EQ(p->ast.main.blocks.at(0).stmts.size(), 7u);
  EXPECT_EQ(p->ast.skills[0].body.blocks.size(), 2u);
}

}  // namespace
}  // namespace ilmr
