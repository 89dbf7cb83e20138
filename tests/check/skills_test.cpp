// The skill table: loading folders (sorted, I/O errors as diagnostics),
// case-insensitive lookup, duplicates, task skills, copies sharing files.
#include "check_helpers.h"
#include "tests/common/temp_dir.h"

namespace ilmr {
namespace {

using test::TempDir;

TEST(SkillTable, LoadsTheStdlibSortedAndFindsAnyCase) {
  SourceManager sm;
  DiagnosticEngine diags;
  SkillTable t;
  t.LoadDir((test::SourceDir() / "stdlib_skills").string(), sm, diags);
  EXPECT_TRUE(diags.All().empty());
  ASSERT_GE(t.size(), 6u);
  EXPECT_EQ(t.Names().front(), "bow");  // bow.ilmr sorts first
  EXPECT_GE(t.Find("TakeBox"), 0);
  EXPECT_EQ(t.At(t.Find("GO_CHARGER")).name, "go_charger");
  EXPECT_TRUE(t.FromLibrary(t.Find("takebox")));
  EXPECT_EQ(t.Find("no_such_skill"), -1);
}

TEST(SkillTable, MissingFolderIsADiagnosticNotACrash) {
  SourceManager sm;
  DiagnosticEngine diags;
  SkillTable t;
  t.LoadDir("/nonexistent/ilmr/skills", sm, diags);
  ASSERT_EQ(diags.All().size(), 1u);
  EXPECT_EQ(diags.All()[0].id, DiagId::CheckSkillLibraryIo);
  EXPECT_EQ(t.size(), 0u);
}

TEST(SkillTable, FolderFilesInNameOrderDuplicatesAndStrayStatements) {
  const TempDir dir("ilmr-skills");
  dir.Write("b.ilmr", "Two:\ngoahead(2)\n");
  dir.Write("a.ilmr", "One:\ngoahead(1)\n\nTwo:\ngoahead(3)\n");
  dir.Write("c.ilmr", "goahead(9)\n\nThree:\ngoahead(3)\n");
  dir.Write("notes.txt", "not a skill");
  SourceManager sm;
  DiagnosticEngine diags;
  SkillTable t;
  t.LoadDir(dir.Path().string(), sm, diags);
  EXPECT_EQ(t.Names(), (std::vector<std::string_view>{"one", "two", "three"}));
  ASSERT_EQ(diags.All().size(), 2u);
  EXPECT_EQ(diags.All()[0].id, DiagId::CheckDuplicateSkill);  // b.ilmr's Two
  EXPECT_EQ(sm.File(diags.All()[0].range.file).Name(), (dir.Path() / "b.ilmr").string());
  EXPECT_EQ(diags.All()[1].id, DiagId::CheckSkillFileHasTask);
  // The first definition wins.
  EXPECT_EQ(sm.File(t.At(t.Find("two")).name_range.file).Name(), (dir.Path() / "a.ilmr").string());
}

TEST(SkillTable, CopiesShareLibraryFilesAndKeepTaskSkillsApart) {
  SourceManager sm;
  DiagnosticEngine diags;
  SkillTable lib;
  lib.LoadDir((test::SourceDir() / "stdlib_skills").string(), sm, diags);
  auto model = LoadRobotModel("moro", sm, diags);
  ASSERT_TRUE(model);
  for (const char* text : {"Mine\n\nMine:\ngoahead(1)\n", "Mine\n\nMine:\ngoahead(2)\n"}) {
    SkillTable t = lib;
    FileId f = sm.Add("task.ilmr", text);
    DiagnosticEngine check_diags;
    Ast ast = Parse(sm, f, check_diags);
    Check(ast, t, *model, sm, check_diags);
    EXPECT_TRUE(check_diags.All().empty());
    EXPECT_EQ(t.size(), lib.size() + 1);
  }
  EXPECT_EQ(lib.Find("mine"), -1);
}

TEST(SkillTable, CheckLibraryFindsErrorsInUnreachedSkills) {
  const TempDir dir("ilmr-skills");
  dir.Write("bad.ilmr", "Bad:\ngoahed(1)\n");
  SourceManager sm;
  DiagnosticEngine diags;
  SkillTable t;
  t.LoadDir(dir.Path().string(), sm, diags);
  ASSERT_TRUE(diags.All().empty());
  CheckLibrary(t, RobotModel{}, sm, diags);
  ASSERT_EQ(diags.All().size(), 1u);
  EXPECT_EQ(diags.All()[0].id, DiagId::CheckUnknownCommand);
}

}  // namespace
}  // namespace ilmr
