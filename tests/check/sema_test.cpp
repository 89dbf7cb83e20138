// The sema fields the lowering relies on (frontend/checker.h): after a check
// with no errors every call is resolved, every argument has its role, param,
// word, device and folded value, and CheckResult lists variables, model
// constants and the skills the task runs.
#include "check_helpers.h"

namespace ilmr {
namespace {

using test::CheckText;

const Stmt& Only(const test::Checked& c, size_t index = 0) {
  return c.MainStmt(0, index);
}

TEST(CheckSema, CommandFormAndArgumentRoles) {
  auto c = CheckText("door = sensor(scanner,door,left,forever)\nturn(d=-90,c=1)\n");
  ASSERT_FALSE(c->diags.HasErrors()) << c->Text();
  const Stmt& s = Only(*c);
  EXPECT_EQ(s.target, CallTarget::Command);
  EXPECT_EQ(s.command, CommandId::Sensor);
  EXPECT_EQ(s.form, 0);
  ASSERT_EQ(s.args.size(), 4u);
  EXPECT_EQ(s.args[0].role, ArgRole::Sensor);
  EXPECT_EQ(s.args[0].device_id, 1);
  EXPECT_EQ(s.args[0].param, 0);
  EXPECT_EQ(s.args[1].role, ArgRole::Object);
  EXPECT_EQ(s.args[1].word, "door");
  EXPECT_EQ(s.args[2].role, ArgRole::Keyword);
  EXPECT_EQ(s.args[2].param, 2);
  EXPECT_EQ(s.args[3].role, ArgRole::Keyword);
  EXPECT_EQ(s.args[3].word, "forever");
  EXPECT_EQ(s.args[3].param, 3);
  const Stmt& t = Only(*c, 1);
  EXPECT_EQ(t.command, CommandId::Turn);
  EXPECT_EQ(t.form, 0);
  EXPECT_EQ(t.args[0].param, 0);
  EXPECT_TRUE(t.args[0].is_const);
  EXPECT_DOUBLE_EQ(t.args[0].const_value, -90);
  EXPECT_EQ(t.args[1].param, 1);
  EXPECT_DOUBLE_EQ(t.args[1].const_value, 1);
}

TEST(CheckSema, KeyedArgumentsInAnyOrder) {
  auto c = CheckText("turn(c=0.5,d=45)\n");
  ASSERT_FALSE(c->diags.HasErrors()) << c->Text();
  EXPECT_EQ(Only(*c).args[0].param, 1);
  EXPECT_EQ(Only(*c).args[1].param, 0);
}

TEST(CheckSema, TurnFormsByArgument) {
  auto c = CheckText("door = sensor(scanner,door)\nturn(left)\nturn(door)\n");
  ASSERT_FALSE(c->diags.HasErrors()) << c->Text();
  EXPECT_EQ(Only(*c, 1).form, 1);
  EXPECT_EQ(Only(*c, 1).args[0].role, ArgRole::Keyword);
  EXPECT_EQ(Only(*c, 2).form, 2);
  EXPECT_EQ(Only(*c, 2).args[0].role, ArgRole::Variable);
  EXPECT_EQ(Only(*c, 2).args[0].word, "door");
}

TEST(CheckSema, WaitOnABareNameWaitsOnTheVariable) {
  auto c = CheckText("t = 5\nwait(t)\nwait(t * 2)\nwait(1.5)\n");
  ASSERT_FALSE(c->diags.HasErrors()) << c->Text();
  EXPECT_EQ(Only(*c, 1).form, 1);
  EXPECT_EQ(Only(*c, 1).args[0].role, ArgRole::Variable);
  EXPECT_EQ(Only(*c, 2).form, 0);
  EXPECT_EQ(Only(*c, 2).args[0].role, ArgRole::Number);
  EXPECT_FALSE(Only(*c, 2).args[0].is_const);
  EXPECT_EQ(Only(*c, 3).form, 0);
  EXPECT_DOUBLE_EQ(Only(*c, 3).args[0].const_value, 1.5);
}

TEST(CheckSema, OptionalParametersAreSkippedForALaterFlag) {
  auto c = CheckText("gotoxy(3,4,r)\ngotoxy(3,4,90,r)\nspeed(0.6,w)\n");
  ASSERT_FALSE(c->diags.HasErrors()) << c->Text();
  const Stmt& g = Only(*c);
  EXPECT_EQ(g.form, 0);
  EXPECT_EQ(g.args[2].role, ArgRole::Keyword);
  EXPECT_EQ(g.args[2].param, 3);
  EXPECT_EQ(Only(*c, 1).args[2].param, 2);
  EXPECT_EQ(Only(*c, 1).args[3].param, 3);
  EXPECT_EQ(Only(*c, 2).args[1].param, 1);
}

TEST(CheckSema, RepeatGroupsCycleThroughTheirParams) {
  auto c = CheckText("createpath(p1,0,0,5,1,6,5)\nfollowpath(p1)\ninit(navi,scanner)\ninit\n");
  ASSERT_FALSE(c->diags.HasErrors()) << c->Text();
  const Stmt& s = Only(*c);
  ASSERT_EQ(s.args.size(), 7u);
  EXPECT_EQ(s.args[0].role, ArgRole::Name);
  EXPECT_EQ(s.args[0].word, "p1");
  std::vector<int> params;
  for (const auto& a : s.args) params.push_back(a.param);
  EXPECT_EQ(params, (std::vector<int>{0, 1, 2, 1, 2, 1, 2}));
  EXPECT_DOUBLE_EQ(s.args[5].const_value, 6);
  EXPECT_EQ(Only(*c, 1).args[0].role, ArgRole::Name);
  EXPECT_EQ(Only(*c, 2).args[0].role, ArgRole::Sensor);
  EXPECT_EQ(Only(*c, 2).args[1].role, ArgRole::Sensor);
  EXPECT_EQ(Only(*c, 3).command, CommandId::Init);
}

TEST(CheckSema, SensorByIdAndActuatorKeyword) {
  auto c = CheckText("actuator(5,on)\nactuator(brake,0.5)\nb = sensor(4)\nwait(b)\n");
  ASSERT_FALSE(c->diags.HasErrors()) << c->Text();
  EXPECT_EQ(Only(*c).args[0].role, ArgRole::Sensor);
  EXPECT_EQ(Only(*c).args[0].device_id, 5);
  EXPECT_EQ(Only(*c).args[0].word, "brake");
  EXPECT_EQ(Only(*c).args[1].role, ArgRole::Keyword);
  EXPECT_EQ(Only(*c, 1).args[1].role, ArgRole::Number);
  EXPECT_EQ(Only(*c, 2).args[0].device_id, 4);
}

TEST(CheckSema, IdentifiersCarryTheirValue) {
  auto c = CheckText("movemode(parking)\n", {"workpartner", true});
  ASSERT_FALSE(c->diags.HasErrors()) << c->Text();
  EXPECT_EQ(Only(*c).args[0].role, ArgRole::Identifier);
  EXPECT_TRUE(Only(*c).args[0].is_const);
  EXPECT_DOUBLE_EQ(Only(*c).args[0].const_value, 6);
}

TEST(CheckSema, RecordPathAndCloseAreDifferentForms) {
  auto c = CheckText("record(todoor)\nrecord(close)\n");
  ASSERT_FALSE(c->diags.HasErrors()) << c->Text();
  EXPECT_EQ(Only(*c).form, 1);
  EXPECT_EQ(Only(*c).args[0].role, ArgRole::Name);
  EXPECT_EQ(Only(*c, 1).form, 0);
  EXPECT_EQ(Only(*c, 1).args[0].role, ArgRole::Keyword);
}

TEST(CheckSema, LocateSetAndGet) {
  auto c = CheckText("locate(2.5,7.8,180)\nx = locate(x)\ngoahead(x)\n");
  ASSERT_FALSE(c->diags.HasErrors()) << c->Text();
  EXPECT_EQ(Only(*c).form, 0);
  EXPECT_EQ(Only(*c, 1).form, 1);
  EXPECT_EQ(Only(*c, 1).args[0].role, ArgRole::Keyword);
  EXPECT_EQ(Only(*c, 2).args[0].role, ArgRole::Number);
}

TEST(CheckSema, BreakTextAndBareBreak) {
  auto c = CheckText("t = turn(d=90,c=1)\nbreak(turn(d=)\nbreak\nbreak(t)\n");
  ASSERT_FALSE(c->diags.HasErrors()) << c->Text();
  EXPECT_EQ(Only(*c, 1).command, CommandId::Break);
  EXPECT_EQ(Only(*c, 1).args[0].role, ArgRole::Text);
  EXPECT_EQ(Only(*c, 1).args[0].param, 0);
  EXPECT_EQ(Only(*c, 2).form, 0);
  EXPECT_TRUE(Only(*c, 2).args.empty());
}

TEST(CheckSema, SkillCallsBareBoundAndWithArguments) {
  auto c = CheckText(
      "Over = Takebox\nwait(Over)\nGo_Charger\nd = 2\nGo1(d)\nGo1(d + "
      "1)\n\nGo1(dist):\ngoahead(dist)\n");
  ASSERT_FALSE(c->diags.HasErrors()) << c->Text();
  const Stmt& over = Only(*c);
  EXPECT_EQ(over.kind, StmtKind::Assign);
  EXPECT_TRUE(over.assign_is_skill_call);
  EXPECT_EQ(over.target, CallTarget::Skill);
  EXPECT_EQ(c->skills.At(over.skill).name, "takebox");
  EXPECT_EQ(over.binding, "over");
  const Stmt& go = Only(*c, 2);
  EXPECT_EQ(go.target, CallTarget::Skill);
  EXPECT_EQ(c->skills.At(go.skill).name, "go_charger");
  const Stmt& d = Only(*c, 3);
  EXPECT_FALSE(d.assign_is_skill_call);
  EXPECT_EQ(d.target, CallTarget::Unresolved);
  const Stmt& g1 = Only(*c, 4);
  EXPECT_EQ(c->skills.At(g1.skill).name, "go1");
  EXPECT_EQ(g1.args[0].role, ArgRole::Variable);
  EXPECT_EQ(g1.args[0].param, 0);
  EXPECT_EQ(Only(*c, 5).args[0].role, ArgRole::Number);
  // The skill's own body is resolved too; its parameter is no global.
  const SkillDef& def = c->ast.skills.at(0);
  EXPECT_EQ(def.body.blocks[0].stmts[0].command, CommandId::Goahead);
  EXPECT_EQ(def.body.blocks[0].stmts[0].args[0].role, ArgRole::Number);
  auto& vars = c->result.variables;
  EXPECT_EQ(std::count(vars.begin(), vars.end(), "dist"), 0);
}

TEST(CheckSema, LibrarySkillBodiesReachedAreResolved) {
  auto c = CheckText("goto_charger\n");
  ASSERT_FALSE(c->diags.HasErrors()) << c->Text();
  int outer = c->skills.Find("goto_charger");
  int inner = c->skills.Find("go_charger");
  ASSERT_GE(outer, 0);
  ASSERT_GE(inner, 0);
  // Callees before callers.
  EXPECT_EQ(c->result.skills_used, (std::vector<int>{inner, outer}));
  const Stmt& call = c->skills.At(outer).body.blocks[0].stmts[0];
  EXPECT_EQ(call.target, CallTarget::Skill);
  EXPECT_EQ(call.skill, inner);
  const Stmt& find = c->skills.At(inner).body.blocks[0].stmts[1];
  EXPECT_EQ(find.command, CommandId::FindTarget);
  EXPECT_EQ(find.args[1].role, ArgRole::Object);
}

TEST(CheckSema, VariablesInOrderAndModelConstants) {
  auto c = CheckText(
      "turns = 0\nb = sensor(battery)\nif(b < lowbattery)\nstop\nendif\n"
      "savepos(pos1)\ngotoxy(pos1)\nturns = turns + 1\n");
  ASSERT_FALSE(c->diags.HasErrors()) << c->Text();
  EXPECT_EQ(c->result.variables, (std::vector<std::string>{"turns", "b", "pos1"}));
  ASSERT_EQ(c->result.constants.count("lowbattery"), 1u);
  EXPECT_DOUBLE_EQ(c->result.constants.at("lowbattery"), 24);
}

TEST(CheckSema, TaskSkillsAreListed) {
  auto c = CheckText("TURN1\n\nTURN1:\ngoahead(1)\n\nTURN2:\ngoahead(2)\n", {"moro", false});
  ASSERT_FALSE(c->diags.HasErrors()) << c->Text();
  EXPECT_EQ(c->result.task_skills, (std::vector<int>{0, 1}));
  EXPECT_EQ(c->result.skills_used, (std::vector<int>{0}));
}

TEST(CheckSema, UnknownFieldOnAHandBuiltTree) {
  // The parser rejects unknown fields itself; the checker stays safe on trees built otherwise.
  SourceManager sm;
  FileId f = sm.Add("t.ilmr", "goahead(d.zz)\n");
  Ast ast;
  ast.file = f;
  Stmt s;
  s.kind = StmtKind::Command;
  s.callee = "goahead";
  s.callee_range = {f, 0, 7};
  s.range = {f, 0, 13};
  Arg a;
  a.range = {f, 8, 12};
  a.value = std::make_unique<Expr>();
  a.value->kind = ExprKind::Field;
  a.value->name = "d";
  a.value->field = "zz";
  a.value->range = {f, 8, 12};
  s.args.push_back(std::move(a));
  Block b;
  b.stmts.push_back(std::move(s));
  ast.main.blocks.push_back(std::move(b));
  SkillTable skills;
  DiagnosticEngine diags;
  Check(ast, skills, RobotModel{}, sm, diags);
  std::vector<DiagId> ids;
  for (const auto& d : diags.All()) ids.push_back(d.id);
  EXPECT_EQ(ids,
            (std::vector<DiagId>{DiagId::CheckUnknownField, DiagId::CheckVariableNeverAssigned}));
}

}  // namespace
}  // namespace ilmr
