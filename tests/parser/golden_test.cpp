// Golden AST dumps of the seed's figures and a few constructs: the tree of
// each example is compared whole with tests/parser/golden/<example>.ast.
// After an intended change of the parser or of DumpAst, regenerate with
//   ILMR_UPDATE_GOLDEN=1 build-*/tests/parser/parser_tests --gtest_filter='Golden*'
// and review the diff.
#include <gtest/gtest.h>

#include <cstdlib>

#include "frontend/ast_dump.h"
#include "parse_helpers.h"

namespace ilmr {
namespace {

const char* const kGoldenExamples[] = {
    "fig20_bring_two_boxes",
    "fig27_concurrent_doors",
    "fig56_loop_test",
    "fig58_abstract_task",
    "cmd_while",
    "cmd_break",
    "expressions",
    "skill_with_params",
};

TEST(Golden, AstDumpsOfExamples) {
  bool update = std::getenv("ILMR_UPDATE_GOLDEN") != nullptr;
  for (const char* name : kGoldenExamples) {
    auto source = test::SourceDir() / "grammar/examples/valid" / (std::string(name) + ".ilmr");
    auto golden = test::SourceDir() / "tests/parser/golden" / (std::string(name) + ".ast");
    auto p = test::ParseText(test::ReadText(source), source.filename().string());
    ASSERT_TRUE(p->diags.All().empty()) << name;
    std::string dump = DumpAst(p->sm, p->ast);
    if (update) {
      std::ofstream(golden, std::ios::binary) << dump;
      continue;
    }
    ASSERT_TRUE(std::filesystem::exists(golden))
        << golden << " is missing; run with ILMR_UPDATE_GOLDEN=1";
    EXPECT_EQ(dump, test::ReadText(golden)) << name;
  }
}

}  // namespace
}  // namespace ilmr
