// One test per checker rule: a wrong input gives exactly its diagnostic at
// the offending name or argument (id, line, column), and a correct near miss
// gives none, so each test fails if its rule breaks either way.
#include <gmock/gmock.h>

#include <set>

#include "check_helpers.h"

namespace ilmr {
namespace {

using test::CheckOptions;
using test::CheckText;

struct Rule {
  const char* name;
  const char* bad;
  std::vector<std::string> want;  // "Id@line:col"
  const char* good;
  const char* robot = "moro";
};

class CheckRule : public testing::TestWithParam<Rule> {};

TEST_P(CheckRule, WrongInputGivesItsDiagnosticAndNearMissNone) {
  const Rule& r = GetParam();
  auto bad = CheckText(r.bad, {r.robot, true});
  EXPECT_TRUE(test::ParseClean(*bad)) << testing::PrintToString(test::ParseIds(*bad));
  EXPECT_EQ(bad->Ids(), r.want) << bad->Text();
  auto good = CheckText(r.good, {r.robot, true});
  EXPECT_TRUE(test::ParseClean(*good)) << testing::PrintToString(test::ParseIds(*good));
  EXPECT_TRUE(good->diags.All().empty()) << good->Text();
}

const Rule kRules[] = {
    {"UnknownCommand",
     "speed(0.3)\ngoahed(3)\n",
     {"CheckUnknownCommand@2:1"},
     "speed(0.3)\ngoahead(3)\n"},
    {"UnknownCommandBare", "Go_Chargr\n", {"CheckUnknownCommand@1:1"}, "Go_Charger\n"},
    {"UnknownSkillInAssign",
     "Over = Takebx\nwait(Over)\n",
     {"CheckUnknownSkill@1:8"},
     "Over = Takebox\nwait(Over)\n"},
    {"ArgCountTooFew", "turn(d=90)\n", {"CheckArgCount@1:1"}, "turn(d=90,c=1)\n"},
    {"ArgCountTooMany", "speed(0.3,w,w)\n", {"CheckArgCount@1:13"}, "speed(0.3,w)\n"},
    {"ArgCountCreatePathOdd",
     "createpath(p,0,0,5)\n",
     {"CheckArgCount@1:1"},
     "createpath(p,0,0,5,1)\n"},
    {"ArgKind", "obsavoid(3)\n", {"CheckArgKind@1:10"}, "obsavoid(on)\n"},
    {"ArgKindKeyedWherePositional", "speed(v=0.3)\n", {"CheckArgKind@1:7"}, "speed(0.3)\n"},
    {"NoMatchingForm", "turn(3)\n", {"CheckNoMatchingForm@1:6"}, "turn(left)\n"},
    {"UnknownKeyword", "followwall(midle)\n", {"CheckUnknownKeyword@1:12"}, "followwall(middle)\n"},
    {"UnknownKeywordAbstractTurn", "turn(rigt)\n", {"CheckUnknownKeyword@1:6"}, "turn(right)\n"},
    {"UnknownNamedArg", "turn(d=90,r=1)\n", {"CheckUnknownNamedArg@1:11"}, "turn(d=90,c=1)\n"},
    {"SpeedAboveMax", "speed(0.81)\n", {"CheckSpeedAboveMax@1:7"}, "speed(0.8)\n"},
    {"SpeedAboveMaxReverse", "speed(-0.9)\n", {"CheckSpeedAboveMax@1:7"}, "speed(-0.8)\n"},
    {"SpeedFoldsArithmetic",
     "speed(0.5 + 0.5)\n",
     {"CheckSpeedAboveMax@1:7"},
     "speed(0.5 - 0.1)\n"},
    {"CurvatureAboveMax",
     "turn(d=90,c=-1.4)\n",
     {"CheckCurvatureAboveMax@1:13"},
     "turn(d=90,c=-1.3)\n"},
    {"BodyPoseRoll",
     "bodypose(r=31)\n",
     {"CheckBodyPoseOutOfRange@1:12"},
     "bodypose(r=30)\n",
     "workpartner"},
    {"BodyPosePitch",
     "bodypose(p=-31)\n",
     {"CheckBodyPoseOutOfRange@1:12"},
     "bodypose(p=-30)\n",
     "workpartner"},
    {"BodyPoseClearance",
     "bodypose(rc=1.5)\n",
     {"CheckBodyPoseOutOfRange@1:13"},
     "bodypose(rc=1)\n",
     "workpartner"},
    {"ActuatorOutOfRange",
     "actuator(leg1,-91)\n",
     {"CheckActuatorOutOfRange@1:15"},
     "actuator(leg1,-90)\n",
     "workpartner"},
    {"ActuatorByIdOutOfRange",
     "actuator(4,100)\n",
     {"CheckActuatorOutOfRange@1:12"},
     "actuator(4,90)\n",
     "workpartner"},
    {"HeadingLocate", "locate(0,0,181)\n", {"CheckHeadingOutOfRange@1:12"}, "locate(0,0,-180)\n"},
    {"HeadingGotoxy", "gotoxy(1,2,-200)\n", {"CheckHeadingOutOfRange@1:12"}, "gotoxy(1,2,180)\n"},
    {"NegativeWait", "wait(-1)\n", {"CheckNegativeWait@1:6"}, "wait(0)\n"},
    {"AdvanceStopNegative",
     "advancestop(-0.5)\n",
     {"CheckValueOutOfRange@1:13"},
     "advancestop(0)\n"},
    {"FollowwallDistanceZero",
     "followwall(left,0)\n",
     {"CheckValueOutOfRange@1:17"},
     "followwall(left,0.1)\n"},
    {"DivisionByZero",
     "x = 1\ny = x / 0\ngoahead(y)\n",
     {"CheckDivisionByZero@2:9"},
     "x = 1\ny = x / 2\ngoahead(y)\n"},
    {"DivisionByFoldedZero",
     "goahead(3 / (1 - 1))\n",
     {"CheckDivisionByZero@1:13"},
     "goahead(3 / (1 + 1))\n"},
    {"UnknownSensor",
     "b = sensor(batery)\nwait(b)\n",
     {"CheckUnknownSensor@1:12"},
     "b = sensor(battery)\nwait(b)\n"},
    {"UnknownSensorId",
     "b = sensor(9)\nwait(b)\n",
     {"CheckUnknownSensor@1:12"},
     "b = sensor(4)\nwait(b)\n"},
    {"UnknownActuator", "actuator(brak,on)\n", {"CheckUnknownSensor@1:10"}, "actuator(brake,on)\n"},
    {"UnknownObject",
     "d = findtarget(scanner,dor)\nwait(d)\n",
     {"CheckUnknownObject@1:24"},
     "d = findtarget(scanner,door)\nwait(d)\n"},
    {"UnknownObjectAmongOtherKinds",
     "d = sensor(scanner,dor)\nwait(d)\n",
     {"CheckUnknownObject@1:20"},
     "d = sensor(scanner,door)\nwait(d)\n"},
    {"UnknownSubsystem", "init(navii)\n", {"CheckUnknownSensor@1:6"}, "init(navi)\n"},
    {"UnknownIdentifier",
     "movemode(whels)\n",
     {"CheckUnknownIdentifier@1:10"},
     "movemode(wheels)\n",
     "workpartner"},
    {"NeverAssignedInExpression",
     "goahead(dist1)\n",
     {"CheckVariableNeverAssigned@1:9"},
     "dist1 = 2\ngoahead(dist1)\n"},
    {"NeverAssignedWholeGotoxy",
     "gotoxy(door)\n",
     {"CheckVariableNeverAssigned@1:8"},
     "door = sensor(scanner,door)\ngotoxy(door)\n"},
    {"NeverAssignedWholeTurn",
     "turn(todoor)\n",
     {"CheckVariableNeverAssigned@1:6"},
     "savepos(todoor)\nturn(todoor)\n"},
    {"NeverAssignedInCondition",
     "if(dor)\nstop\nendif\n",
     {"CheckVariableNeverAssigned@1:4"},
     "dor = sensor(scanner,door)\nif(dor)\nstop\nendif\n"},
    {"ModelConstantIsNoVariable",
     "b = sensor(battery)\nif(b < lowbatery)\nstop\nendif\n",
     {"CheckVariableNeverAssigned@2:8"},
     "b = sensor(battery)\nif(b < lowbattery)\nstop\nendif\n"},
    {"AssignedInsideSkillCounts",
     "wait(box)\n",
     {"CheckWaitNeverBound@1:6"},
     "Takebox\nwait(box)\n"},
    {"WaitNeverBound",
     "goahead(3)\nwait(done)\n",
     {"CheckWaitNeverBound@2:6"},
     "done = goahead(3)\nwait(done)\n"},
    {"WaitOnPlainAssignment", "wait(x)\n", {"CheckWaitNeverBound@1:6"}, "x = 1\nwait(x)\n"},
    {"WaitOnWhile",
     "wait(w)\n",
     {"CheckWaitNeverBound@1:6"},
     "n = 0\nw = while(n < 2)\nn = n + 1\nendwhile\nwait(w)\n"},
    {"BreakMatchesNothing",
     "followwall(middle)\nbreak(folowwall)\n",
     {"CheckBreakMatchesNothing@2:7"},
     "followwall(middle)\nbreak(followwall)\n"},
    {"BreakBySourceText",
     "turn(left)\nbreak(turn(d=)\n",
     {"CheckBreakMatchesNothing@2:7"},
     "turn(d=90,c=1)\nbreak(turn(d=)\n"},
    {"BreakByVariable",
     "goahead(3)\nbreak(go1)\n",
     {"CheckBreakMatchesNothing@2:7"},
     "go1 = goahead(3)\nbreak(go1)\n"},
    {"BreakWhile", "break(whilst)\n", {"CheckBreakMatchesNothing@1:7"}, "break(while)\n"},
    {"RecursiveDirect",
     "Loop1\n\nLoop1:\ngoahead(1)\nLoop1\n",
     {"CheckRecursiveSkill@5:1"},
     "Loop1\n\nLoop1:\ngoahead(1)\n"},
    {"RecursiveIndirect",
     "A1\n\nA1:\nB1\n\nB1:\nA1\n",
     {"CheckRecursiveSkill@7:1"},
     "A1\n\nA1:\nB1\n\nB1:\ngoahead(1)\n"},
    {"RecursiveThroughBinding",
     "A1\n\nA1:\nx = A1\nwait(x)\n",
     {"CheckRecursiveSkill@4:5"},
     "A1\n\nA1:\nx = Takebox\nwait(x)\n"},
    {"RecordCloseNotOpen",
     "record(close)\nrecord(p1)\n",
     {"CheckRecordCloseNotOpen@1:8"},
     "record(p1)\nrecord(close)\n"},
    {"PriorityNotFirst",
     "if(1 > 0)\nstop\npriority = highest\nendif\n",
     {"CheckPriorityNotFirst@3:1"},
     "if(1 > 0)\npriority = highest\nstop\nendif\n"},
    {"SkillArgCount",
     "Turn1(90)\n\nTurn1(a, c):\nt = turn(d=a, c=c)\nwait(t)\n",
     {"CheckSkillArgCount@1:1"},
     "Turn1(90, 1)\n\nTurn1(a, c):\nt = turn(d=a, c=c)\nwait(t)\n"},
    {"SkillArgCountBound",
     "x = Turn1\nwait(x)\n\nTurn1(a):\ngoahead(a)\n",
     {"CheckSkillArgCount@1:5"},
     "x = Turn1(1)\nwait(x)\n\nTurn1(a):\ngoahead(a)\n"},
    {"SkillParamsAreVariablesInTheBody",
     "Go1(2)\n\nGo1(d):\ngoahead(e)\n",
     {"CheckVariableNeverAssigned@4:9"},
     "Go1(2)\n\nGo1(d):\ngoahead(d)\n"},
    {"SkillUnknownNamedArg",
     "Go1(e=2)\n\nGo1(d):\ngoahead(d)\n",
     {"CheckUnknownNamedArg@1:5"},
     "Go1(d=2)\n\nGo1(d):\ngoahead(d)\n"},
    {"DuplicateSkill",
     "Takebox\n\nTakebox:\nmanipulate(take)\n",
     {"CheckDuplicateSkill@3:1"},
     "Takebox2\n\nTakebox2:\nmanipulate(take)\n"},
    {"SkillNamedLikeCommand",
     "goahead(1)\n\nTurn:\ngoahead(1)\n",
     {"CheckSkillNamedLikeCommand@3:1"},
     "goahead(1)\n\nTurn3:\ngoahead(1)\n"},
    {"UnusedVariableWarning",
     "x = 1\ngoahead(2)\n",
     {"CheckUnusedVariable@1:1"},
     "x = 1\ngoahead(x)\n"},
    {"UnreachableAfterBareBreak",
     "goahead(1)\nbreak\ngoahead(2)\n",
     {"CheckUnreachableAfterBreak@3:1"},
     "goahead(1)\nbreak(goahead)\ngoahead(2)\n"},
    {"NotBindableWarning", "s = stop\ncont\n", {"CheckNotBindable@1:1"}, "stop\ncont\n"},
    // BAD-INPUTS S-11: a loop that starts nothing, never waits and leaves
    // its condition alone spins at the instruction budget.
    {"BusyLoopOnAConstantCondition",
     "while(1 == 1)\nendwhile\n",
     {"CheckBusyLoop@1:1"},
     "while(1 == 1)\nwait(1)\nendwhile\n"},
    {"BusyLoopPollingAVariable",
     "d = sensor(scanner,door)\nwhile(d.status == 0)\nendwhile\ngotoxy(d)\n",
     {"CheckBusyLoop@2:1"},
     "d = sensor(scanner,door)\nwhile(d.status == 0)\nwait(0.1)\nendwhile\ngotoxy(d)\n"},
    {"BusyLoopThatChangesSomethingElse",
     "i = 0\nj = 0\nwhile(i < 10)\nj = j + 1\nendwhile\ngoahead(j)\n",
     {"CheckBusyLoop@3:1"},
     "i = 0\nwhile(i < 10)\ni = i + 1\nendwhile\ngoahead(i)\n"},
    {"ChecksInsideCheckRegion",
     "check\ngoahed(3)\ncheckend\n",
     {"CheckUnknownCommand@2:1"},
     "check\ngoahead(3)\ncheckend\n"},
};

INSTANTIATE_TEST_SUITE_P(Rules, CheckRule, testing::ValuesIn(kRules),
                         [](const testing::TestParamInfo<Rule>& p) { return p.param.name; });

TEST(CheckRules, TenMistakesGiveTenDiagnosticsAtTheirLines) {
  auto c = CheckText(
      "speed(0.3)\n"              // 1 fine
      "goahed(3)\n"               // 2 unknown command
      "speed(2)\n"                // 3 speed above max
      "turn(d=90,c=5)\n"          // 4 curvature
      "followwall(midle)\n"       // 5 keyword
      "b = sensor(batery)\n"      // 6 sensor
      "gotoxy(nowhere)\n"         // 7 never assigned
      "wait(ghost)\n"             // 8 wait never bound
      "locate(0,0,400)\n"         // 9 heading
      "record(close)\n"           // 10 record close
      "break(nothing_like_it)\n"  // 11 break
      "x = 1 / 0\n"               // 12 division
      "wait(x)\n"
      "wait(b)\n");
  EXPECT_TRUE(test::ParseClean(*c)) << testing::PrintToString(test::ParseIds(*c));
  std::vector<std::string> lines = c->IdLines();
  std::sort(lines.begin(), lines.end(), [](const std::string& a, const std::string& b) {
    return std::stoi(a.substr(a.find('@') + 1)) < std::stoi(b.substr(b.find('@') + 1));
  });
  EXPECT_EQ(lines,
            (std::vector<std::string>{
                "CheckUnknownCommand@2", "CheckSpeedAboveMax@3", "CheckCurvatureAboveMax@4",
                "CheckUnknownKeyword@5", "CheckUnknownSensor@6", "CheckVariableNeverAssigned@7",
                "CheckWaitNeverBound@8", "CheckHeadingOutOfRange@9", "CheckRecordCloseNotOpen@10",
                "CheckBreakMatchesNothing@11", "CheckDivisionByZero@12"}))
      << c->Text();
}

TEST(CheckRules, ABusyLoopSaysWhatItSpinsOn) {
  auto never = CheckText("while(1 == 1)\nendwhile\n");
  ASSERT_EQ(never->diags.All().size(), 1u) << never->Text();
  EXPECT_EQ(never->diags.All()[0].severity, Severity::Warning);
  EXPECT_EQ(never->diags.All()[0].message,
            "busy loop: this `while` starts no command, never waits and its condition cannot "
            "change; it spins at the instruction budget every tick; it never ends");
  auto polls = CheckText("d = sensor(scanner,door)\nx = 0\nwhile(d.status == x)\nendwhile\n");
  ASSERT_EQ(polls->diags.All().size(), 1u) << polls->Text();
  EXPECT_EQ(polls->diags.All()[0].message,
            "busy loop: this `while` starts no command, never waits and does not change `d` or "
            "`x`, which its condition reads; it spins at the instruction budget every tick until "
            "another block changes it; `wait` or an `if` guard waits without spinning");
  // A loop whose body starts a command (here a skill's, or one in an `if`)
  // yields while it runs; break, stop, cont and clear do not count.
  EXPECT_TRUE(
      CheckText("while(1 == 1)\nif(1 == 1)\ngoahead(1)\nendif\nendwhile\n")->diags.All().empty());
  EXPECT_EQ(CheckText("while(1 == 1)\nstop\ncont\nendwhile\n")->Ids(),
            (std::vector<std::string>{"CheckBusyLoop@1:1"}));
  // A `break` in the body may end it: said so, not "never ends".
  auto breaks = CheckText("x = 0\nwhile(1 == 1)\nif(x > 0)\nbreak(while)\nendif\nendwhile\n");
  ASSERT_EQ(breaks->diags.All().size(), 1u) << breaks->Text();
  EXPECT_THAT(breaks->diags.All()[0].message, testing::HasSubstr("only a `break` in it ends it"));
  // A loop that is never entered is not one.
  EXPECT_TRUE(CheckText("while(1 == 0)\nendwhile\n")->diags.All().empty());
}

TEST(CheckRules, UnknownCommandSuggestsAndFixes) {
  auto c = CheckText("goahed(3)\n");
  ASSERT_EQ(c->diags.All().size(), 1u);
  const Diagnostic& d = c->diags.All()[0];
  EXPECT_EQ(d.message, "unknown command or skill `goahed`; did you mean `goahead`?");
  ASSERT_TRUE(d.fixit.has_value());
  EXPECT_EQ(d.fixit->replacement, "goahead");
  EXPECT_EQ(c->sm.Text(d.fixit->range), "goahed");
  auto far = CheckText("xyzzyplugh(3)\n");
  ASSERT_EQ(far->diags.All().size(), 1u);
  EXPECT_FALSE(far->diags.All()[0].fixit.has_value());
  EXPECT_EQ(far->diags.All()[0].message, "unknown command or skill `xyzzyplugh`");
}

// An out-of-range literal gets a fix-it to the nearest value the robot
// allows (the language server's quick fix), pointing at the value only.
TEST(CheckRules, OutOfRangeValuesFixToTheLimit) {
  struct Case {
    const char* text;
    const char* value;
    const char* fix;
  };
  for (const Case& k :
       {Case{"speed(1.5)\n", "1.5", "0.8"}, Case{"speed(-2)\n", "-2", "-0.8"},
        Case{"turn(d=90, c=3)\n", "3", "1.333"}, Case{"locate(0,0,181)\n", "181", "180"},
        Case{"bodypose(rc=5)\n", "5", "0.1"}, Case{"wait(-1)\n", "-1", "0"},
        Case{"advancestop(-0.5)\n", "-0.5", "0"}}) {
    auto c = CheckText(k.text);
    ASSERT_EQ(c->diags.All().size(), 1u) << k.text;
    const Diagnostic& d = c->diags.All()[0];
    ASSERT_TRUE(d.fixit.has_value()) << k.text;
    EXPECT_EQ(c->sm.Text(d.fixit->range), k.value) << k.text;
    EXPECT_EQ(d.fixit->replacement, k.fix) << k.text;
  }
}

TEST(CheckRules, SkillNamesAreSuggestedToo) {
  auto c = CheckText("Go_Chager\n");
  ASSERT_EQ(c->diags.All().size(), 1u);
  EXPECT_EQ(c->diags.All()[0].message,
            "unknown command or skill `go_chager`; did you mean `go_charger`?");
}

// `speed(0.5,0.5)` has the right count; what is wrong is the second
// argument, which must be the flag `w` (issue 27, "Also").
TEST(CheckRules, AWrongOptionalArgumentIsNamedNotCounted) {
  auto c = CheckText("speed(0.5,0.5)\n");
  ASSERT_EQ(c->diags.All().size(), 1u) << c->Text();
  EXPECT_EQ(c->diags.All()[0].id, DiagId::CheckArgKind) << c->Text();
  EXPECT_EQ(c->diags.All()[0].message, "argument 2 of `speed` must be `w`, found `0.5`");
  auto three = CheckText("speed(0.5,w,1)\n");
  ASSERT_EQ(three->diags.All().size(), 1u) << three->Text();
  EXPECT_EQ(three->diags.All()[0].id, DiagId::CheckArgCount) << three->Text();
}

TEST(CheckRules, MessagesNameTheLimits) {
  auto c = CheckText("speed(1.5)\nturn(d=90,c=2)\nwait(-2)\n");
  ASSERT_EQ(c->diags.All().size(), 3u) << c->Text();
  // A static limit refusal names the model and its file (issue 27).
  EXPECT_EQ(c->diags.All()[0].message,
            "speed 1.5 m/s is beyond the maximum ±0.8 m/s of moro (model/models/moro.ini)");
  EXPECT_EQ(c->diags.All()[1].message,
            "curvature 2 1/m is beyond the maximum ±1.333 1/m of moro (model/models/moro.ini)");
  EXPECT_EQ(c->diags.All()[2].message, "`wait(-2)` with a negative time");
}

TEST(CheckRules, RecursionMessageNamesTheCycleAndPointsAtTheDefinition) {
  auto c = CheckText("A1\n\nA1:\nB1\n\nB1:\nA1\n");
  ASSERT_EQ(c->diags.All().size(), 1u) << c->Text();
  const Diagnostic& d = c->diags.All()[0];
  EXPECT_EQ(d.message, "skill `a1` calls itself through `a1` → `b1` → `a1`");
  ASSERT_EQ(d.notes.size(), 1u);
  EXPECT_EQ(c->At(d.notes[0].range).line, 3u);
}

TEST(CheckRules, PriorityNotFirstNotesTheOpener) {
  auto c = CheckText("b = sensor(battery)\nif(b < 24)\nstop\npriority = highest\nendif\n");
  ASSERT_EQ(c->diags.All().size(), 1u) << c->Text();
  const Diagnostic& d = c->diags.All()[0];
  EXPECT_EQ(d.id, DiagId::CheckPriorityNotFirst);
  ASSERT_EQ(d.notes.size(), 1u);
  EXPECT_EQ(d.notes[0].message, "`if` opened here");
  EXPECT_EQ(c->At(d.notes[0].range).line, 2u);
}

TEST(CheckRules, DuplicateSkillNotesTheFirstDefinition) {
  auto c = CheckText("Twice:\ngoahead(1)\n\nTwice:\ngoahead(2)\n", {"moro", false});
  ASSERT_EQ(c->diags.All().size(), 1u) << c->Text();
  const Diagnostic& d = c->diags.All()[0];
  EXPECT_EQ(d.id, DiagId::CheckDuplicateSkill);
  EXPECT_EQ(c->At(d.range).line, 4u);
  ASSERT_EQ(d.notes.size(), 1u);
  EXPECT_EQ(c->At(d.notes[0].range).line, 1u);
}

TEST(CheckRules, UnreachableLibrarySkillsAreNotCheckedAgainstTheTasksRobot) {
  // clap uses the horn; diffdrive has none, but this task never claps.
  auto c = CheckText("goahead(1)\n", {"diffdrive", true});
  EXPECT_TRUE(c->diags.All().empty()) << c->Text();
  auto claps = CheckText("clap\n", {"diffdrive", true});
  EXPECT_FALSE(claps->diags.All().empty());
}

TEST(CheckRules, Figure20StyleTaskHasNoWarnings) {
  auto c = CheckText(
      "Init()\nTurns = 0\nObsavoid(on)\nWhile(Turns<2)\nMyDoor=sensor(scanner,door)\n"
      "Wait(MyDoor)\nGotoxy(MyDoor)\nOver=Takebox\nWait(Over)\nTurns = Turns + 1\nEndWhile\n\n"
      "Battery=sensor(battery)\nIf(Battery<lowbattery)\nPriority=Highest\nGo_Charger\nEndIf\n");
  EXPECT_EQ(c->diags.All().size(), 0u) << c->Text();
  EXPECT_EQ(c->diags.WarningCount(), 0u);
}

}  // namespace
}  // namespace ilmr

namespace ilmr {
namespace {

// Every Check* diagnostic of the registry has a rule above (or, for the few
// that need a folder or a hand-built tree, a named test elsewhere here).
TEST(CheckRules, EveryCheckDiagnosticHasARuleTest) {
  std::set<std::string> covered = {
      "CheckSkillFileHasTask",  // skills_test.cpp
      "CheckSkillLibraryIo",    // skills_test.cpp
      "CheckUnknownField",      // sema_test.cpp (the parser rejects bad fields first)
      "CheckNoteDefinedHere",   // DuplicateSkillNotesTheFirstDefinition, recursion
      "CheckNoteOpenedHere",    // PriorityNotFirstNotesTheOpener
      "CheckTooManyVariables",  // reliability/bad_text_test.cpp: at the limit and one past it
      "CheckSkillTooDeep",      // reliability/bad_text_test.cpp: at the limit and one past it
      "CheckConstantOverflow",  // reliability/bad_text_test.cpp: overflowing constant arithmetic
  };
  for (const Rule& r : kRules) {
    for (const auto& w : r.want) covered.insert(w.substr(0, w.find('@')));
  }
  for (size_t i = 0; i < static_cast<size_t>(DiagId::kCount); ++i) {
    std::string name(Info(static_cast<DiagId>(i)).name);
    if (name.rfind("Check", 0) != 0) continue;
    EXPECT_TRUE(covered.count(name)) << name << " has no rule test";
  }
}

}  // namespace
}  // namespace ilmr
