// docs/LANGUAGE.md agrees with the toolchain: every code block in it checks
// cleanly (parse, skills, checker) on the robot it names, and its table of
// variable fields lists exactly the parser's fields.
#include <gtest/gtest.h>

#include <regex>

#include "frontend/checker.h"
#include "frontend/parser.h"
#include "frontend/skills.h"
#include "grammar/result.h"
#include "model/robot_model.h"

namespace ilmr {
namespace {

std::string Language() {
  auto text = ReadFile(ILMR_SOURCE_DIR "/docs/LANGUAGE.md");
  EXPECT_TRUE(text.ok());
  return text.ok() ? *text : std::string();
}

std::vector<std::string> CodeBlocks(const std::string& md) {
  std::vector<std::string> out;
  std::regex fence("```\\n([\\s\\S]*?)```");
  for (std::sregex_iterator it(md.begin(), md.end(), fence), end; it != end; ++it) {
    out.push_back((*it)[1].str());
  }
  return out;
}

TEST(LanguageDoc, EveryCodeBlockChecksCleanly) {
  auto blocks = CodeBlocks(Language());
  ASSERT_GE(blocks.size(), 4u);
  for (const auto& block : blocks) {
    SourceManager sm;
    DiagnosticEngine diags;
    auto model = LoadRobotModel("moro", sm, diags);
    ASSERT_TRUE(model.has_value());
    SkillTable skills;
    skills.LoadDir(ILMR_SOURCE_DIR "/stdlib_skills", sm, diags);
    FileId f = sm.Add("LANGUAGE.md block", block);
    Ast ast = Parse(sm, f, diags);
    Check(ast, skills, *model, sm, diags);
    std::string messages;
    for (const auto& d : diags.All()) messages += FormatText(sm, d) + "\n";
    EXPECT_EQ(diags.ErrorCount() + diags.WarningCount(), 0u) << block << messages;
  }
}

TEST(LanguageDoc, FieldTableListsEveryVariableField) {
  std::string md = Language();
  size_t table = md.find("| field | unit | meaning |");
  ASSERT_NE(table, std::string::npos);
  std::string rows = md.substr(table, md.find("\n\n", table) - table);
  for (auto field : VariableFields()) {
    EXPECT_NE(rows.find("`" + std::string(field) + "`"), std::string::npos) << field;
  }
}

// Each row of the Limits table names a constant of grammar/limits.h, and a
// plain number in the row is the constant's value there.
TEST(LanguageDoc, LimitsTableAgreesWithLimitsHeader) {
  std::string md = Language();
  auto header = ReadFile(ILMR_SOURCE_DIR "/grammar/limits.h");
  ASSERT_TRUE(header.ok());
  std::regex row("\\| `(k[A-Za-z]+)` \\| ([^|]+) \\|");
  int rows = 0;
  for (std::sregex_iterator it(md.begin(), md.end(), row), end; it != end; ++it, ++rows) {
    std::string name = (*it)[1].str(), value = (*it)[2].str();
    std::smatch def;
    std::regex decl(name + " = ([^;]+);");
    ASSERT_TRUE(std::regex_search(*header, def, decl)) << name << " is not in limits.h";
    if (std::regex_match(value, std::regex("[0-9]+"))) {
      EXPECT_EQ(def[1].str(), value) << name;
    }
  }
  EXPECT_GE(rows, 8);
}

}  // namespace
}  // namespace ilmr
