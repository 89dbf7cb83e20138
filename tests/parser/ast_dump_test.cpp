// DumpAst: the stable tree text of `ilmrc ast`, compared whole (golden).
#include "frontend/ast_dump.h"

#include <gtest/gtest.h>

#include "parse_helpers.h"

namespace ilmr {
namespace {

TEST(AstDump, GoldenTree) {
  auto p = test::ParseText(
      "x = locate(x)\n"
      "loop = while(n < 2)\n"
      "  break(turn(d=)\n"
      "endwhile\n"
      "\n"
      "if(door.x => -1)\n"
      "  priority = highest\n"
      "  turn(d=90, c=0.2)\n"
      "endif\n"
      "Skill(a):\n"
      "  oops(\n");
  EXPECT_EQ(p->Ids(), std::vector<std::string>{"ParseExpectedExpression@11"});
  EXPECT_EQ(DumpAst(p->sm, p->ast),
            "main\n"
            "  block 1:1\n"
            "    command 1:1 x = locate (args 1)\n"
            "      arg 1:12\n"
            "        name 1:12 x\n"
            "    while 2:1 loop =\n"
            "      binary 2:14 <\n"
            "        name 2:14 n\n"
            "        number 2:18 2\n"
            "      block 3:3\n"
            "        command 3:3 break (args 1)\n"
            "          arg 3:9 text \"turn(d=\"\n"
            "  block 6:1\n"
            "    if 6:1\n"
            "      binary 6:4 >=\n"
            "        field 6:4 door.x\n"
            "        unary 6:14 -\n"
            "          number 6:15 1\n"
            "      block 7:3\n"
            "        priority 7:3 highest\n"
            "        command 8:3 turn (args 2)\n"
            "          arg 8:8 d=\n"
            "            number 8:10 90\n"
            "          arg 8:14 c=\n"
            "            number 8:16 0.2\n"
            "skill 10:1 skill(a)\n"
            "  block 11:3\n"
            "    error 11:3\n");
}

TEST(AstDump, UnclosedBlocksAreMarked) {
  auto p = test::ParseText("w = while(a)\n");
  EXPECT_EQ(DumpAst(p->sm, p->ast),
            "main\n"
            "  block 1:1\n"
            "    while 1:1 w = (unclosed)\n"
            "      name 1:11 a\n");
}

TEST(AstDump, IsDeterministic) {
  std::string text =
      test::ReadText(test::SourceDir() / "grammar/examples/valid/fig20_bring_two_boxes.ilmr");
  auto a = test::ParseText(text);
  auto b = test::ParseText(text);
  EXPECT_EQ(DumpAst(a->sm, a->ast), DumpAst(b->sm, b->ast));
  EXPECT_NE(DumpAst(a->sm, a->ast).find("assign 26:1 over\n                  name 26:6 takebox\n"),
            std::string::npos);
}

}  // namespace
}  // namespace ilmr
