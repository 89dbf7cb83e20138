// The parser: AST shapes (blocks split by blank lines, bindings, named and
// raw arguments, nesting, skills with parameters, expressions) and partial
// trees with correct ranges after errors.
#include <gtest/gtest.h>

#include "grammar/limits.h"
#include "parse_helpers.h"

namespace ilmr {
namespace {

using test::ParseText;
using test::StmtAt;

TEST(Parser, BlocksAreSplitByBlankLinesOnly) {
  auto p = ParseText("\n\na\nb\n\n\n\nc\n// comment-only line is not blank\nd\n\n");
  EXPECT_TRUE(p->diags.All().empty());
  ASSERT_EQ(p->ast.main.blocks.size(), 2u);
  EXPECT_EQ(p->ast.main.blocks[0].stmts.size(), 2u);
  ASSERT_EQ(p->ast.main.blocks[1].stmts.size(), 2u);
  EXPECT_EQ(StmtAt(p->ast.main, 1, 1).callee, "d");
  EXPECT_EQ(p->At(p->ast.main.blocks[1].range).line, 8u);
}

TEST(Parser, CommentLineBetweenBlankLinesIsOneSeparator) {
  auto p = ParseText("a\n\n// c\n\nb\n");
  EXPECT_EQ(p->ast.main.blocks.size(), 2u);
}

TEST(Parser, BlankLinesInsideBodies) {
  auto p = ParseText("while(a)\nb\n\nc\nendwhile\n");
  ASSERT_TRUE(p->diags.All().empty()) << testing::PrintToString(p->Ids());
  const Stmt& w = StmtAt(p->ast.main, 0, 0);
  ASSERT_EQ(w.kind, StmtKind::While);
  EXPECT_EQ(w.body->blocks.size(), 2u);
}

TEST(Parser, CommandWithNamedArgs) {
  auto p = ParseText("Turn(D=90, c=0.2)\n");
  const Stmt& s = StmtAt(p->ast.main, 0, 0);
  EXPECT_EQ(s.kind, StmtKind::Command);
  EXPECT_EQ(s.callee, "turn");
  EXPECT_TRUE(s.has_parens);
  ASSERT_EQ(s.args.size(), 2u);
  EXPECT_EQ(s.args[0].key, "d");
  EXPECT_EQ(s.args[0].value->kind, ExprKind::Number);
  EXPECT_DOUBLE_EQ(s.args[0].value->number, 90);
  EXPECT_EQ(p->At(s.args[0].key_range).col, 6u);
  EXPECT_EQ(s.args[1].key, "c");
  EXPECT_EQ(p->sm.Text(s.range), "Turn(D=90, c=0.2)");
}

TEST(Parser, BareWordsAreNames) {
  auto p = ParseText("door = sensor(Scanner, door, LEFT, forever)\n");
  const Stmt& s = StmtAt(p->ast.main, 0, 0);
  EXPECT_EQ(s.binding, "door");
  ASSERT_EQ(s.args.size(), 4u);
  for (const auto& a : s.args) EXPECT_EQ(a.value->kind, ExprKind::Name);
  EXPECT_EQ(s.args[0].value->name, "scanner");
  EXPECT_EQ(s.args[2].value->name, "left");
}

TEST(Parser, BindingsAndAssignments) {
  auto p = ParseText("x=locate(x)\nOver=Takebox\nok = stop\nn = 3\nn = n + 1\nInit\ninit()\n");
  ASSERT_TRUE(p->diags.All().empty());
  const auto& b = p->ast.main.blocks[0].stmts;
  EXPECT_EQ(b[0].kind, StmtKind::Command);
  EXPECT_EQ(b[0].binding, "x");
  EXPECT_EQ(b[0].callee, "locate");
  // A bare non-command name: an Assign the checker may turn into a skill call.
  EXPECT_EQ(b[1].kind, StmtKind::Assign);
  EXPECT_EQ(b[1].binding, "over");
  EXPECT_EQ(b[1].expr->kind, ExprKind::Name);
  EXPECT_EQ(b[1].expr->name, "takebox");
  // A bare catalog command is a bound call.
  EXPECT_EQ(b[2].kind, StmtKind::Command);
  EXPECT_EQ(b[2].callee, "stop");
  EXPECT_FALSE(b[2].has_parens);
  EXPECT_EQ(b[3].kind, StmtKind::Assign);
  EXPECT_EQ(b[4].expr->kind, ExprKind::Binary);
  EXPECT_EQ(b[5].kind, StmtKind::Command);
  EXPECT_FALSE(b[5].has_parens);
  EXPECT_TRUE(b[6].has_parens);
  EXPECT_TRUE(b[6].args.empty());
}

TEST(Parser, BreakRawTextArgument) {
  auto p = ParseText("break(Turn(d=)\nbreak(followwall)\nbreak\nbreak()\n");
  ASSERT_TRUE(p->diags.All().empty());
  const auto& b = p->ast.main.blocks[0].stmts;
  ASSERT_EQ(b[0].args.size(), 1u);
  EXPECT_EQ(b[0].args[0].text, "turn(d=");
  EXPECT_EQ(b[0].args[0].value, nullptr);
  EXPECT_EQ(p->At(b[0].args[0].range).col, 7u);
  EXPECT_EQ(b[1].args[0].text, "followwall");
  EXPECT_FALSE(b[2].has_parens);
  EXPECT_TRUE(b[3].has_parens);
  EXPECT_TRUE(b[3].args.empty());
}

TEST(Parser, IfWhileNestingAndRanges) {
  auto p =
      ParseText("loop = While(cnt<5)\n  If(door)\n    cnt = cnt + 1\n  EndIf // Door\nEndWhile\n");
  ASSERT_TRUE(p->diags.All().empty());
  const Stmt& w = StmtAt(p->ast.main, 0, 0);
  EXPECT_EQ(w.kind, StmtKind::While);
  EXPECT_EQ(w.binding, "loop");
  EXPECT_EQ(w.expr->kind, ExprKind::Binary);
  EXPECT_EQ(w.expr->op, BinOp::Lt);
  EXPECT_EQ(p->At(w.opener_range).col, 8u);
  EXPECT_EQ(p->At(w.closer_range).line, 5u);
  EXPECT_EQ(p->At(w.range).line, 1u);
  EXPECT_EQ(p->sm.End(w.range).line, 5u);
  const Stmt& i = StmtAt(*w.body, 0, 0);
  EXPECT_EQ(i.kind, StmtKind::If);
  EXPECT_EQ(i.expr->kind, ExprKind::Name);
  EXPECT_EQ(p->At(i.closer_range).line, 4u);
  EXPECT_EQ(p->At(i.closer_range).col, 3u);
  EXPECT_EQ(StmtAt(*i.body, 0, 0).kind, StmtKind::Assign);
}

TEST(Parser, PriorityAndCheck) {
  auto p = ParseText("Priority = Highest\ncheck\ngoahead(3)\nturn(left)\ncheckend\n");
  ASSERT_TRUE(p->diags.All().empty());
  EXPECT_EQ(StmtAt(p->ast.main, 0, 0).kind, StmtKind::Priority);
  const Stmt& c = StmtAt(p->ast.main, 0, 1);
  EXPECT_EQ(c.kind, StmtKind::Check);
  EXPECT_EQ(c.body->blocks.at(0).stmts.size(), 2u);
}

TEST(Parser, SkillsWithAndWithoutParams) {
  auto p =
      ParseText("TURN1\n\nTURN1:\nspeed(-0.4)\n\nwait(1)\nTurn2(Angle, c):\nturn(d=angle,c=c)\n");
  ASSERT_TRUE(p->diags.All().empty()) << testing::PrintToString(p->Ids());
  EXPECT_EQ(p->ast.main.blocks.size(), 1u);
  ASSERT_EQ(p->ast.skills.size(), 2u);
  EXPECT_EQ(p->ast.skills[0].name, "turn1");
  EXPECT_TRUE(p->ast.skills[0].params.empty());
  EXPECT_EQ(p->ast.skills[0].body.blocks.size(), 2u);
  EXPECT_EQ(p->At(p->ast.skills[0].name_range).line, 3u);
  EXPECT_EQ(p->ast.skills[1].name, "turn2");
  ASSERT_EQ(p->ast.skills[1].params.size(), 2u);
  EXPECT_EQ(p->ast.skills[1].params[0].name, "angle");
  EXPECT_EQ(p->At(p->ast.skills[1].params[1].range).col, 14u);
}

TEST(Parser, SkillOnlyFileHasEmptyMain) {
  auto p = ParseText("// a library\n\nclap:\nactuator(brake,on)\n");
  EXPECT_TRUE(p->ast.main.blocks.empty());
  EXPECT_EQ(p->ast.skills.size(), 1u);
}

TEST(Parser, ExpressionPrecedence) {
  auto p = ParseText("x = 1 + 2 * -3 < (4 - 5) / 6\n");
  ASSERT_TRUE(p->diags.All().empty());
  const Expr& e = *StmtAt(p->ast.main, 0, 0).expr;
  ASSERT_EQ(e.kind, ExprKind::Binary);
  EXPECT_EQ(e.op, BinOp::Lt);
  EXPECT_EQ(e.lhs->op, BinOp::Add);
  EXPECT_EQ(e.lhs->rhs->op, BinOp::Mul);
  EXPECT_EQ(e.lhs->rhs->rhs->kind, ExprKind::Unary);
  EXPECT_EQ(e.rhs->op, BinOp::Div);
  EXPECT_EQ(e.rhs->lhs->op, BinOp::Sub);
  EXPECT_EQ(p->sm.Text(e.rhs->lhs->range), "(4 - 5)");
}

TEST(Parser, LeftAssociativeSubtraction) {
  auto p = ParseText("x = 10 - 3 - 2\n");
  const Expr& e = *StmtAt(p->ast.main, 0, 0).expr;
  EXPECT_EQ(e.op, BinOp::Sub);
  EXPECT_EQ(e.lhs->kind, ExprKind::Binary);
  EXPECT_EQ(e.rhs->kind, ExprKind::Number);
}

TEST(Parser, SeedGreaterEqAndFields) {
  auto p = ParseText("if(door.X => 2)\nendif\n");
  ASSERT_TRUE(p->diags.All().empty());
  const Expr& e = *StmtAt(p->ast.main, 0, 0).expr;
  EXPECT_EQ(e.op, BinOp::Ge);
  EXPECT_EQ(e.lhs->kind, ExprKind::Field);
  EXPECT_EQ(e.lhs->name, "door");
  EXPECT_EQ(e.lhs->field, "x");
  EXPECT_EQ(VariableFields().size(), 7u);
}

TEST(Parser, PartialTreeAfterErrors) {
  auto p = ParseText("goahead(1)\nturn(d=90 c=1)\nspeed(0.3)\n");
  ASSERT_EQ(p->Ids(), std::vector<std::string>{"ParseExpected@2"});
  EXPECT_EQ(p->At(p->diags.All()[0].range).col, 11u);
  const auto& b = p->ast.main.blocks.at(0).stmts;
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[0].kind, StmtKind::Command);
  EXPECT_EQ(b[1].kind, StmtKind::Error);
  EXPECT_EQ(p->sm.Text(b[1].range), "turn(d=90 c=1)");
  EXPECT_EQ(b[2].callee, "speed");
}

TEST(Parser, BrokenConditionStillOpensTheBlock) {
  auto p = ParseText("if(a <)\ngoahead(1)\nendif\nstop\n");
  ASSERT_EQ(p->Ids(), std::vector<std::string>{"ParseExpectedExpression@1"});
  const Stmt& i = StmtAt(p->ast.main, 0, 0);
  EXPECT_EQ(i.kind, StmtKind::If);
  ASSERT_NE(i.expr, nullptr);
  EXPECT_EQ(i.expr->kind, ExprKind::Error);
  EXPECT_TRUE(i.closer_range.Valid());
  EXPECT_EQ(StmtAt(p->ast.main, 0, 1).callee, "stop");
}

TEST(Parser, UnclosedIfAtEndOfFile) {
  auto p = ParseText("a\nif(door)\n  b\n");
  ASSERT_EQ(p->Ids(), std::vector<std::string>{"ParseExpectedEndif@2"});
  EXPECT_NE(p->diags.All()[0].message.find("at line 2"), std::string::npos);
  const Stmt& i = StmtAt(p->ast.main, 0, 1);
  EXPECT_EQ(i.kind, StmtKind::If);
  EXPECT_FALSE(i.closer_range.Valid());
  EXPECT_EQ(i.body->blocks.size(), 1u);
}

TEST(Parser, MisspeltCloserGetsADidYouMean) {
  auto p = ParseText("while(a)\n  if(b)\n    c\n  endiff\nendwhile\n");
  ASSERT_EQ(p->Ids(), std::vector<std::string>{"ParseCrossedBlock@5"});
  ASSERT_EQ(p->diags.All()[0].notes.size(), 1u);
  EXPECT_EQ(p->At(p->diags.All()[0].notes[0].range).line, 4u);
  auto q = ParseText("if(b)\n  c\nEndIff\n");
  ASSERT_EQ(q->Ids(), std::vector<std::string>{"ParseExpectedEndif@1"});
  ASSERT_EQ(q->diags.All()[0].notes.size(), 1u);
  EXPECT_EQ(q->diags.All()[0].notes[0].message, "did you mean `endif`?");
  EXPECT_EQ(q->At(q->diags.All()[0].notes[0].range).line, 3u);
  // A far word gets no hint.
  auto r = ParseText("if(b)\n  goahead\n");
  ASSERT_EQ(r->diags.All().size(), 1u);
  EXPECT_TRUE(r->diags.All()[0].notes.empty());
}

TEST(Parser, EveryUnclosedBlockIsReported) {
  auto p = ParseText("while(a)\nif(b)\ncheck\n");
  // In source order, although the innermost is found first.
  EXPECT_EQ(p->Ids(), (std::vector<std::string>{"ParseExpectedEndwhile@1", "ParseExpectedEndif@2",
                                                "ParseExpectedCheckend@3"}));
}

TEST(Parser, CrossedBlockClosesTheInnerOne) {
  auto p = ParseText("while(a)\nif(b)\nc\nendwhile\nendif\nd\n");
  ASSERT_EQ(p->Ids(), std::vector<std::string>{"ParseCrossedBlock@4"});
  EXPECT_NE(p->diags.All()[0].message.find(
                "`endwhile` closes `while` at line 1, but `if` opened at line 2"),
            std::string::npos);
  const Stmt& w = StmtAt(p->ast.main, 0, 0);
  EXPECT_EQ(p->At(w.closer_range).line, 4u);
  EXPECT_FALSE(StmtAt(*w.body, 0, 0).closer_range.Valid());
  EXPECT_EQ(StmtAt(p->ast.main, 0, 1).callee, "d");
}

TEST(Parser, StrayClosers) {
  auto p = ParseText("endif\na\nendwhile\ncheckend\n");
  EXPECT_EQ(p->Ids(), (std::vector<std::string>{"ParseUnmatchedClose@1", "ParseUnmatchedClose@3",
                                                "ParseUnmatchedClose@4"}));
  EXPECT_EQ(p->ast.main.blocks.size(), 1u);
}

TEST(Parser, OneDiagnosticPerLine) {
  auto p = ParseText("x = = ) ( #\ny = (1 +\n");
  EXPECT_EQ(p->Ids(),
            (std::vector<std::string>{"LexUnexpectedChar@1", "ParseExpectedExpression@2"}));
}

TEST(Parser, BadBindingKeepsTheStructure) {
  auto p = ParseText("f = if(a)\nb\nendif\nc = check\ncheckend\nd = endif\n");
  EXPECT_EQ(p->Ids(), (std::vector<std::string>{"ParseBadBinding@1", "ParseBadBinding@4",
                                                "ParseBadBinding@6"}));
  EXPECT_EQ(StmtAt(p->ast.main, 0, 1).kind, StmtKind::Check);
  EXPECT_EQ(StmtAt(p->ast.main, 0, 0).kind, StmtKind::If);
}

TEST(Parser, NestingAtAndPastTheLimit) {
  auto nest = [](int n) {
    std::string s;
    for (int i = 0; i < n; ++i) s += "if(a)\n";
    s += "b\n";
    for (int i = 0; i < n; ++i) s += "endif\n";
    return s + "after\n";
  };
  auto at = ParseText(nest(limits::kMaxNesting));
  EXPECT_TRUE(at->diags.All().empty());
  auto past = ParseText(nest(limits::kMaxNesting + 1));
  ASSERT_EQ(past->Ids(), std::vector<std::string>{"ParseNestingTooDeep@" +
                                                  std::to_string(limits::kMaxNesting + 1)});
  // The skipped block ends at its own closer: `after` is parsed at top level.
  EXPECT_EQ(past->ast.main.blocks.at(0).stmts.back().callee, "after");
}

TEST(Parser, ExpressionDepthAtAndPastTheLimit) {
  auto parens = [](int n) {
    return "x = " + std::string(n, '(') + "1" + std::string(n, ')') + "\n";
  };
  EXPECT_TRUE(ParseText(parens(limits::kMaxExprDepth))->diags.All().empty());
  EXPECT_EQ(ParseText(parens(limits::kMaxExprDepth + 1))->Ids(),
            std::vector<std::string>{"ParseNestingTooDeep@1"});
  auto minus = [](int n) { return "x = " + std::string(n, '-') + "1\n"; };
  EXPECT_TRUE(ParseText(minus(limits::kMaxExprDepth))->diags.All().empty());
  EXPECT_EQ(ParseText(minus(limits::kMaxExprDepth + 1))->Ids(),
            std::vector<std::string>{"ParseNestingTooDeep@1"});
}

TEST(Parser, ArgumentCountAtAndPastTheLimit) {
  auto call = [](size_t n) {
    std::string s = "createpath(p";
    for (size_t i = 1; i < n; ++i) s += ",1";
    return s + ")\n";
  };
  EXPECT_TRUE(ParseText(call(limits::kMaxArguments))->diags.All().empty());
  EXPECT_EQ(ParseText(call(limits::kMaxArguments + 1))->Ids(),
            std::vector<std::string>{"ParseTooManyArguments@1"});
}

TEST(Parser, BadSkillHeaderStillStartsTheSkill) {
  auto p = ParseText("a\nTurn1(90):\nb\n");
  ASSERT_EQ(p->Ids(), std::vector<std::string>{"ParseBadSkillHeader@2"});
  ASSERT_EQ(p->ast.skills.size(), 1u);
  EXPECT_EQ(p->ast.skills[0].name, "turn1");
  EXPECT_EQ(p->ast.skills[0].body.blocks.size(), 1u);
}

TEST(Parser, SkillHeaderEndsAnOpenIf) {
  auto p = ParseText("if(a)\nb\nS:\nc\n");
  EXPECT_EQ(p->Ids(), std::vector<std::string>{"ParseExpectedEndif@1"});
  EXPECT_EQ(p->ast.skills.size(), 1u);
}

TEST(Parser, EmptyAndCommentOnlyFiles) {
  for (std::string text : {"", "\n\n\n", "// nothing\n", "   "}) {
    auto p = ParseText(text);
    EXPECT_TRUE(p->diags.All().empty());
    EXPECT_TRUE(p->ast.main.blocks.empty());
    EXPECT_TRUE(p->ast.skills.empty());
  }
}

}  // namespace
}  // namespace ilmr
