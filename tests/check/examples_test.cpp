// The grammar examples through the checker: every grammar/examples/valid file
// checks with no error and no warning against its robot (moro, or the one a
// leading `// robot: NAME` line names) with the stdlib skills loaded; every
// grammar/examples/invalid/check_*.ilmr gives exactly the error its first
// line expects (`// expect error [Id] line N`); the stdlib skills themselves
// are clean.
#include <regex>
#include <set>

#include "check_helpers.h"

namespace ilmr {
namespace {

using test::CheckText;
using test::IlmrFiles;
using test::ReadText;
using test::RobotOf;
using test::SourceDir;

TEST(CheckExamples, ValidFilesCheckCleanly) {
  auto files = IlmrFiles(SourceDir() / "grammar/examples/valid");
  ASSERT_GE(files.size(), 30u);
  for (const auto& f : files) {
    std::string text = ReadText(f);
    auto c = CheckText(text, {RobotOf(text), true});
    EXPECT_TRUE(test::ParseClean(*c))
        << f.filename() << ": " << testing::PrintToString(test::ParseIds(*c));
    EXPECT_TRUE(c->diags.All().empty()) << f.filename() << " (" << RobotOf(text) << "):\n"
                                        << c->Text();
  }
}

TEST(CheckExamples, InvalidCheckFilesGiveTheirExpectedError) {
  static const std::regex re(R"(^// expect error \[(\w+)\] line (\d+))");
  auto files = IlmrFiles(SourceDir() / "grammar/examples/invalid", "check_");
  ASSERT_GE(files.size(), 20u);
  for (const auto& f : files) {
    std::string text = ReadText(f);
    std::smatch m;
    ASSERT_TRUE(std::regex_search(text, m, re)) << f.filename() << " has no expectation line";
    auto c = CheckText(text, {RobotOf(text), true});
    EXPECT_TRUE(test::ParseClean(*c))
        << f.filename() << ": " << testing::PrintToString(test::ParseIds(*c));
    std::vector<std::string> want = {m[1].str() + "@" + m[2].str()};
    EXPECT_EQ(c->IdLines(), want) << f.filename() << ":\n" << c->Text();
  }
}

TEST(CheckExamples, StdlibSkillsAreCleanOnMoro) {
  auto c = CheckText("", {"moro", true});
  EXPECT_TRUE(test::ParseClean(*c)) << testing::PrintToString(test::ParseIds(*c));
  CheckLibrary(c->skills, c->model, c->sm, c->diags);
  EXPECT_TRUE(c->diags.All().empty()) << c->Text();
  for (const char* name : {"takebox", "go_charger", "goto_charger", "clap", "shake", "bow"}) {
    EXPECT_GE(c->skills.Find(name), 0) << name;
  }
}

}  // namespace
}  // namespace ilmr
