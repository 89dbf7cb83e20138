// The generated sections of the docs match their tables: docs/LANGUAGE.md's
// command reference is what ilmr-docs generates from the catalog, and
// docs/ROBOT_MODEL.md's parameter table what it generates from the model.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "docs/gen/docs_gen.h"
#include "grammar/catalog_reference.h"
#include "grammar/command_catalog.h"
#include "grammar/result.h"
#include "model/robot_model.h"
#include "tests/common/temp_dir.h"

namespace ilmr::docs {
namespace {

std::string Read(const std::string& rel) {
  auto text = ReadFile(std::string(ILMR_SOURCE_DIR) + "/" + rel);
  EXPECT_TRUE(text.ok()) << rel;
  return text.ok() ? *text : std::string();
}

void ExpectUpToDate(const std::string& file, std::string_view section) {
  std::string text = Read(file);
  auto have = ExtractSection(text, section);
  ASSERT_TRUE(have.ok()) << have.error();
  std::string want = FindSection(section)->generate();
  EXPECT_EQ(*have, want) << file << " is out of date; run `ilmr-docs --write " << file << "`:\n"
                         << DiffLines(*have, want);
}

TEST(GeneratedDocs, LanguageCommandReferenceIsUpToDate) {
  ExpectUpToDate("docs/LANGUAGE.md", "commands");
}

TEST(GeneratedDocs, LanguageFieldTableIsUpToDate) {
  ExpectUpToDate("docs/LANGUAGE.md", "fields");
}

TEST(GeneratedDocs, RobotModelParameterTableIsUpToDate) {
  ExpectUpToDate("docs/ROBOT_MODEL.md", "parameters");
}

TEST(GeneratedDocs, ReliabilityFaultKindsAreUpToDate) {
  ExpectUpToDate("docs/RELIABILITY.md", "faults");
}

TEST(GeneratedDocs, EveryCatalogCommandHasItsHeadingExampleAndForms) {
  std::string ref = CommandReference();
  for (const auto& c : Catalog()) {
    EXPECT_NE(ref.find("\n#### " + std::string(c.name) + "\n"), std::string::npos) << c.name;
    for (const auto& f : c.forms) {
      if (!f.syntax.empty()) {
        EXPECT_NE(ref.find("`" + std::string(f.syntax) + "`"), std::string::npos) << f.syntax;
      }
    }
    EXPECT_NE(ref.find(std::string(c.help.substr(1))), std::string::npos) << c.name;
  }
}

TEST(GeneratedDocs, RangesNameTheirRobotModelParameter) {
  std::string ref = CommandReference();
  EXPECT_NE(ref.find("±`max_speed`"), std::string::npos);
  EXPECT_NE(ref.find("±`max_curvature`"), std::string::npos);
  EXPECT_NE(ref.find("`body_roll_min`…`body_roll_max`"), std::string::npos);
}

TEST(GeneratedDocs, EveryKnownParameterIsInTheTable) {
  std::string table = ParameterReference();
  for (const auto& p : ModelKeys()) {
    EXPECT_NE(table.find("| `" + std::string(p.name) + "`"), std::string::npos) << p.name;
  }
  // Each row says what a bad entry of its key becomes (the key table's rule).
  EXPECT_NE(table.find("| a bad entry becomes |"), std::string::npos);
  EXPECT_NE(table.find("| `wheelbase` | m | 0.65 × robot_length | 0.01…100 | **refused** |"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("| `max_speed` | m/s | 0.8 | 0.01…10 | 0.2 |"), std::string::npos) << table;
}

TEST(Sections, ExtractAndReplace) {
  std::string text =
      "intro\n" + BeginMarker("commands") + "\nold\n" + EndMarker("commands") + "\noutro\n";
  EXPECT_EQ(*ExtractSection(text, "commands"), "old\n");
  auto next = ReplaceSection(text, "commands", "new\nlines");
  ASSERT_TRUE(next.ok());
  EXPECT_EQ(*ExtractSection(*next, "commands"), "new\nlines\n");
  EXPECT_EQ(next->substr(0, 6), "intro\n");
  EXPECT_EQ(next->substr(next->size() - 6), "outro\n");
  EXPECT_EQ(SectionsIn(text), std::vector<std::string_view>{"commands"});
}

TEST(Sections, MissingOrDoubledMarkersAreErrors) {
  EXPECT_FALSE(ExtractSection("no markers\n", "commands").ok());
  std::string begin_only = BeginMarker("commands") + "\nx\n";
  EXPECT_FALSE(ExtractSection(begin_only, "commands").ok());
  std::string twice = BeginMarker("commands") + "\n" + BeginMarker("commands") + "\n" +
                      EndMarker("commands") + "\n";
  EXPECT_FALSE(ExtractSection(twice, "commands").ok());
  // A marker quoted inside a line is not a marker.
  std::string quoted = "see `" + BeginMarker("commands") + "`\n";
  EXPECT_TRUE(SectionsIn(quoted).empty());
}

TEST(Diff, ShowsTheFirstDifferingLines) {
  EXPECT_EQ(DiffLines("a\nb\nc\n", "a\nb\nc\n"), "");
  std::string d = DiffLines("a\nb\nc\n", "a\nB\nc\n", 10);
  EXPECT_NE(d.find("@@ line 11 @@"), std::string::npos) << d;
  EXPECT_NE(d.find("-b\n"), std::string::npos) << d;
  EXPECT_NE(d.find("+B\n"), std::string::npos) << d;
  EXPECT_EQ(d.find("-a"), std::string::npos) << d;
}

int RunDocs(const std::string& args) {
  std::string cmd = std::string(ILMR_BINARY_DIR) + "/docs/gen/ilmr-docs " + args + " 2>/dev/null";
  int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(Tool, CheckFailsOnADriftedFileAndWriteRepairsIt) {
  const test::TempDir dir("ilmr-docs");
  const std::string path = dir.File("language_copy.md");
  std::string text = Read("docs/LANGUAGE.md");
  auto drifted = ReplaceSection(text, "commands", "stale\n");
  ASSERT_TRUE(drifted.ok());
  std::ofstream(path, std::ios::binary) << *drifted;
  EXPECT_EQ(RunDocs("--check " + path), 1);
  EXPECT_EQ(RunDocs("--write " + path), 0);
  EXPECT_EQ(RunDocs("--check " + path), 0);
  auto repaired = ReadFile(path);
  ASSERT_TRUE(repaired.ok());
  EXPECT_EQ(*repaired, text);
  EXPECT_EQ(RunDocs("--check " + dir.File("does_not_exist.md")), 2);
}

}  // namespace
}  // namespace ilmr::docs
