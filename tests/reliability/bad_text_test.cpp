// Bad text inputs (tasks, skills, ROBO.INI, worlds) through the libraries,
// one test per defect of issue 10 from its reproducer; the catalogue IDs of
// /work/shared/BAD-INPUTS.md (S-02, S-06, M-03, ...) are in the names.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <string>

#include "bytecode/compile.h"
#include "bytecode/verify.h"
#include "frontend/lexer_directive.h"
#include "grammar/diagnostics.h"
#include "grammar/limits.h"
#include "grammar/source.h"
#include "model/robot_model.h"
#include "simulator/vehicle.h"
#include "simulator/world.h"

namespace ilmr {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

struct Compiled {
  SourceManager sm;
  DiagnosticEngine diags;
  std::optional<Program> program;
  std::string error;

  std::string Text() const {
    std::string out;
    for (const auto& d : diags.All()) out += FormatText(sm, d) + "\n";
    return out;
  }
  size_t Count(DiagId id) const {
    size_t n = 0;
    for (const auto& d : diags.All()) n += d.id == id;
    return n;
  }
  const Diagnostic* First(DiagId id) const {
    for (const auto& d : diags.All()) {
      if (d.id == id) return &d;
    }
    return nullptr;
  }
  LineCol At(DiagId id) const {
    const Diagnostic* d = First(id);
    return d ? sm.Begin(d->range) : LineCol{};
  }
};

std::unique_ptr<Compiled> Compile(std::string text, std::string robot = "moro") {
  auto c = std::make_unique<Compiled>();
  CompileOptions opts;
  opts.robot = std::move(robot);
  auto r = CompileSource(c->sm.Add("task.ilmr", std::move(text)), opts, c->sm, c->diags);
  if (r) {
    c->program = std::move(*r);
  } else {
    c->error = r.error();
  }
  return c;
}

// ---- defect 2 (S-06): number literals out of range --------------------------

TEST(NumberLiterals, OverflowIsAnErrorAtTheLiteralNotZero) {
  // The reproducer: `speed(1` + 400 zeros `)` checked clean and ran as speed(0).
  auto c = Compile("speed(1" + std::string(400, '0') + ")\n");
  EXPECT_FALSE(c->program) << c->Text();
  ASSERT_EQ(c->Count(DiagId::LexNumberOutOfRange), 1u) << c->Text();
  EXPECT_EQ(c->At(DiagId::LexNumberOutOfRange).line, 1u);
  EXPECT_EQ(c->At(DiagId::LexNumberOutOfRange).col, 7u);
  EXPECT_THAT(c->Text(), HasSubstr("(401 characters)"));
}

TEST(NumberLiterals, UnderflowToZeroIsAnError) {
  auto c = Compile("wait(0." + std::string(400, '0') + "1)\n");
  EXPECT_FALSE(c->program) << c->Text();
  EXPECT_EQ(c->Count(DiagId::LexNumberOutOfRange), 1u) << c->Text();
}

TEST(NumberLiterals, LongButFiniteLiteralsAreValues) {
  // 20 digits and 300 digits are large but finite: not errors.
  auto c = Compile("wait(99999999999999999999)\nwait(1" + std::string(300, '0') + ")\n");
  EXPECT_EQ(c->Count(DiagId::LexNumberOutOfRange), 0u) << c->Text();
  EXPECT_TRUE(c->program) << c->Text();
}

TEST(NumberLiterals, ConstantArithmeticThatOverflowsIsAnError) {
  const std::string big = "1" + std::string(300, '0');
  auto c = Compile("wait(" + big + " * " + big + ")\n");
  EXPECT_FALSE(c->program) << c->Text();
  EXPECT_EQ(c->Count(DiagId::CheckConstantOverflow), 1u) << c->Text();
  EXPECT_EQ(c->At(DiagId::CheckConstantOverflow).col, 6u);
}

// ---- defect 3 (S-02): CR-only and mixed line ends --------------------------

TEST(LineEnds, CrOnlyEndsTheCommentAndLinesCountRight) {
  // The reproducer: with old-Mac line ends a `//` comment hid every following
  // statement and the check passed.
  auto c = Compile("// comment\rspeed(99)\rnosuchcommand(1)\r");
  EXPECT_FALSE(c->program);
  EXPECT_EQ(c->At(DiagId::CheckSpeedAboveMax).line, 2u) << c->Text();
  EXPECT_EQ(c->At(DiagId::CheckUnknownCommand).line, 3u) << c->Text();
}

TEST(LineEnds, MixedLineEndsGiveTheRightLineAndColumn) {
  SourceManager sm;
  FileId f = sm.Add("t", "a\r\nbb\rccc\nd");
  const SourceFile& file = sm.File(f);
  EXPECT_EQ(file.LineCount(), 4u);
  EXPECT_EQ(file.LineText(2), "bb");
  EXPECT_EQ(file.LineText(3), "ccc");
  EXPECT_EQ(sm.Begin({f, 8, 9}).line, 3u);  // the last `c`
  EXPECT_EQ(sm.Begin({f, 8, 9}).col, 3u);
  EXPECT_EQ(sm.Begin({f, 10, 11}).line, 4u);
  // A blank line between two statements still separates blocks with CR.
  auto c = Compile("speed(0.2)\r\rspeed(0.3)\r");
  ASSERT_TRUE(c->program) << c->Text();
  auto n = Compile("speed(0.2)\n\nspeed(0.3)\n");
  ASSERT_TRUE(n->program);
  EXPECT_EQ(c->program->blocks.size(), n->program->blocks.size());
}

TEST(LineEnds, RobotModelAndWorldAcceptCrOnly) {
  SourceManager sm;
  DiagnosticEngine diags;
  RobotModel m = ParseRobotModel(
      sm, sm.Add("r.ini", "[PARAMETERS]\rmax_speed 0.3\rmax_accel 0.2\r[END]\r"), diags);
  EXPECT_DOUBLE_EQ(m.max_speed, 0.3);
  EXPECT_DOUBLE_EQ(m.max_accel, 0.2);
  EXPECT_TRUE(diags.All().empty()) << diags.All().size();
  sim::World w =
      sim::ParseWorld(sm, sm.Add("w.world", "name w\rstart 3 4 0\rbox 5 5 1 1\r"), diags);
  EXPECT_TRUE(w.has_start);
  EXPECT_DOUBLE_EQ(w.start.x, 3);
  EXPECT_EQ(w.boxes.size(), 1u);
  EXPECT_EQ(LeadingDirective("// robot: diffdrive\rspeed(0.1)\r", "robot"), "diffdrive");
}

// ---- defect 4 (S-02, M-03): a UTF-8 byte-order mark ------------------------

constexpr char kBom[] = "\xEF\xBB\xBF";

TEST(ByteOrderMark, IsSkippedInATask) {
  auto c = Compile(std::string(kBom) + "speed(0.2)\n");
  EXPECT_TRUE(c->program) << c->Text();
  EXPECT_TRUE(c->diags.All().empty()) << c->Text();
  // Columns count from the first real character.
  auto e = Compile(std::string(kBom) + "speed(99)\n");
  EXPECT_EQ(e->At(DiagId::CheckSpeedAboveMax).col, 7u) << e->Text();
}

TEST(ByteOrderMark, DoesNotDropTheFirstSectionOfARobotModel) {
  // The reproducer: a BOM before [PARAMETERS] dropped the section, so
  // speed(0.5) passed on a 0.3 m/s robot.
  SourceManager sm;
  DiagnosticEngine diags;
  RobotModel m = ParseRobotModel(
      sm, sm.Add("slow.ini", std::string(kBom) + "[PARAMETERS]\nmax_speed 0.3\n[END]\n"), diags);
  EXPECT_DOUBLE_EQ(m.max_speed, 0.3);
  EXPECT_TRUE(diags.All().empty());
}

TEST(ByteOrderMark, DoesNotDropTheStartOfAWorldOrADirective) {
  SourceManager sm;
  DiagnosticEngine diags;
  sim::World w =
      sim::ParseWorld(sm, sm.Add("w.world", std::string(kBom) + "start 3 4 90\n"), diags);
  EXPECT_TRUE(w.has_start);
  EXPECT_DOUBLE_EQ(w.start.y, 4);
  EXPECT_TRUE(diags.All().empty());
  EXPECT_EQ(LeadingDirective(std::string(kBom) + "// robot: diffdrive\n", "robot"), "diffdrive");
}

// ---- defect 5: every limit of grammar/limits.h checked before lowering -----

std::string Variables(size_t n) {
  std::string text;
  for (size_t i = 0; i < n; ++i) text += "v" + std::to_string(i) + " = 1\n";
  return text;
}

TEST(Limits, VariablesAtTheLimitCompileAndOnePastIsACheckError) {
  auto at = Compile(Variables(limits::kMaxVariables));
  EXPECT_EQ(at->Count(DiagId::CheckTooManyVariables), 0u);
  ASSERT_TRUE(at->program) << at->error;
  EXPECT_EQ(at->program->variables.size(), limits::kMaxVariables);
  // The reproducer had 70,000: it checked clean, then the image was refused
  // with "internal error".
  auto past = Compile(Variables(70000));
  EXPECT_FALSE(past->program);
  EXPECT_THAT(past->error, Not(HasSubstr("internal error")));
  ASSERT_EQ(past->Count(DiagId::CheckTooManyVariables), 1u);
  EXPECT_EQ(past->At(DiagId::CheckTooManyVariables).line, limits::kMaxVariables + 1);
}

// Skills s1 → s2 → … → sN; the task calls s1.
std::string SkillChain(int n) {
  std::string text = "s1\n\n";
  for (int i = 1; i <= n; ++i) {
    text += "s" + std::to_string(i) + ":\n";
    text += i < n ? "s" + std::to_string(i + 1) + "\n\n" : "wait(0.1)\n\n";
  }
  return text;
}

TEST(Limits, SkillCallsNestUpToTheLimit) {
  auto at = Compile(SkillChain(limits::kMaxSkillDepth));
  EXPECT_TRUE(at->program) << at->Text();
  auto past = Compile(SkillChain(limits::kMaxSkillDepth + 1));
  EXPECT_FALSE(past->program);
  ASSERT_EQ(past->Count(DiagId::CheckSkillTooDeep), 1u) << past->Text();
  EXPECT_EQ(past->At(DiagId::CheckSkillTooDeep).line, 1u);
  EXPECT_THAT(past->Text(), HasSubstr("33 deep; the limit is 32"));
}

std::string Params(size_t n) {
  std::string s;
  for (size_t i = 0; i < n; ++i) s += (i ? ", p" : "p") + std::to_string(i);
  return s;
}

TEST(Limits, SkillParametersUpToTheArgumentLimit) {
  const size_t n = limits::kMaxArguments;
  // The deepest value stack the frontend allows: every argument pushed and
  // the last one an expression as deep as the parser accepts.
  std::string deep = std::string(limits::kMaxExprDepth - 1, '(') + "1" +
                     std::string(limits::kMaxExprDepth - 1, ')');
  std::string args;
  for (size_t i = 0; i + 1 < n; ++i) args += "1, ";
  args += deep;
  auto at = Compile("k(" + args + ")\n\nk(" + Params(n) + "):\nwait(p0)\n");
  ASSERT_TRUE(at->program) << at->Text() << at->error;
  EXPECT_TRUE(Verify(*at->program).ok());
  auto past = Compile("k(1)\n\nk(" + Params(n + 1) + "):\nwait(p0)\n");
  EXPECT_FALSE(past->program);
  EXPECT_EQ(past->Count(DiagId::ParseTooManyArguments), 1u) << past->Text();
  EXPECT_THAT(past->error, Not(HasSubstr("internal error")));
}

// ---- defect 11 (S-09): a cap on diagnostics --------------------------------

TEST(DiagnosticCap, HundredThousandStrayEndifsGiveAShortReport) {
  std::string text;
  for (int i = 0; i < 100000; ++i) text += "endif\n";
  auto c = Compile(std::move(text));
  EXPECT_FALSE(c->program);
  EXPECT_EQ(c->diags.ErrorCount(), 100000u);
  ASSERT_EQ(c->diags.All().size(), limits::kMaxDiagnostics + 1);
  const Diagnostic& last = c->diags.All().back();
  EXPECT_EQ(last.id, DiagId::CliMoreDiagnostics);
  const size_t dropped = 100000 - limits::kMaxDiagnostics;
  EXPECT_EQ(last.message, fmt::format("{} more diagnostics not shown; the limit is {}", dropped,
                                      limits::kMaxDiagnostics));
  EXPECT_EQ(c->diags.Dropped(), dropped);
}

TEST(DiagnosticCap, AbsorbKeepsTheCountsAndTheCap) {
  DiagnosticEngine a, b;
  for (int i = 0; i < 60; ++i) a.Emit(DiagId::CheckDivisionByZero, {});
  for (int i = 0; i < 250; ++i) b.Emit(DiagId::CheckUnusedVariable, {}, "x");
  a.Absorb(std::move(b));
  EXPECT_EQ(a.ErrorCount(), 60u);
  EXPECT_EQ(a.WarningCount(), 250u);
  ASSERT_EQ(a.All().size(), limits::kMaxDiagnostics + 1);
  const size_t dropped = 60 + 250 - limits::kMaxDiagnostics;
  EXPECT_EQ(a.Dropped(), dropped);
  EXPECT_EQ(a.All().back().message, fmt::format("{} more diagnostics not shown; the limit is {}",
                                                dropped, limits::kMaxDiagnostics));
  EXPECT_EQ(b.All().size(), 0u);
}

TEST(DiagnosticCap, UnderTheCapNothingIsAdded) {
  auto c = Compile("speed(99)\n");
  EXPECT_EQ(c->diags.Dropped(), 0u);
  EXPECT_EQ(c->Count(DiagId::CliMoreDiagnostics), 0u);
}

// ---- defect 13 (M-07): the simulator's geometry parameters are known -------

TEST(RobotModelWarnings, SimulatorGeometryIsNotUnknown) {
  SourceManager sm;
  DiagnosticEngine diags;
  RobotModel m = ParseRobotModel(sm,
                                 sm.Add("geo.ini",
                                        "[PARAMETERS]\nwheelbase 0.9\ntrack 0.5\n"
                                        "articulation 0.6\nmax_decel 2\nfootprint_offset -0.1\n"
                                        "[END]\n"),
                                 diags);
  for (const auto& d : diags.All()) ADD_FAILURE() << FormatText(sm, d);
  auto p = sim::VehicleParams::FromModel(m);
  EXPECT_DOUBLE_EQ(p.wheelbase, 0.9);
  EXPECT_DOUBLE_EQ(p.track, 0.5);
  EXPECT_DOUBLE_EQ(p.half_articulated, 0.6);
  EXPECT_DOUBLE_EQ(p.max_decel, 2);
  EXPECT_DOUBLE_EQ(p.footprint_offset, -0.1);
}

// M-04: geometry has no conservative value, so a zero wheelbase (or a
// misspelt one) refuses the model: it never reaches the simulator's
// division by the wheelbase; a bad max_decel is dropped and derived.
TEST(RobotModelWarnings, BadGeometryRefusesTheModelAndABadBrakingLimitIsDerived) {
  SourceManager sm;
  DiagnosticEngine diags;
  RobotModel m = ParseRobotModel(
      sm, sm.Add("geo.ini", "[PARAMETERS]\nwheelbase 0\nmax_decel nan\n[END]\n"), diags);
  ASSERT_EQ(diags.All().size(), 2u);
  EXPECT_EQ(diags.All()[0].id, DiagId::ModelRefused);
  EXPECT_THAT(FormatText(sm, diags.All()[0]), HasSubstr("geo.ini:2:11: error: parameter "
                                                        "`wheelbase` = 0 is outside 0.01…100"));
  EXPECT_EQ(diags.All()[1].id, DiagId::ModelValueOutOfRange);
  EXPECT_THAT(diags.All()[1].message, HasSubstr("1.5 × max_accel (derived)"));
  EXPECT_TRUE(m.refused);
  EXPECT_EQ(m.parameters.count("wheelbase"), 0u);
  auto p = sim::VehicleParams::FromModel(m);
  EXPECT_GT(p.wheelbase, 0);
  DiagnosticEngine brake;
  RobotModel d =
      ParseRobotModel(sm, sm.Add("brake.ini", "[PARAMETERS]\nmax_decel nan\n[END]\n"), brake);
  EXPECT_FALSE(d.refused);
  EXPECT_TRUE(d.degraded);
  EXPECT_DOUBLE_EQ(sim::VehicleParams::FromModel(d).max_decel, 1.5 * d.max_accel);
  // A misspelling counts as the key it meant, missing: refused too.
  DiagnosticEngine typo;
  RobotModel t =
      ParseRobotModel(sm, sm.Add("typo.ini", "[PARAMETERS]\nwheelbse 0.9\n[END]\n"), typo);
  ASSERT_EQ(typo.All().size(), 1u);
  EXPECT_THAT(typo.All()[0].message,
              HasSubstr("unknown parameter `wheelbse`, most likely `wheelbase`"));
  EXPECT_TRUE(t.refused);
}

}  // namespace
}  // namespace ilmr
