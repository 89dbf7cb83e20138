// The one compile pipeline (bytecode/compile.h): its stages, where it stops
// and why, and that every tool's route through it gives the same program.
#include <gtest/gtest.h>

#include "bytecode/compile.h"
#include "bytecode/image.h"
#include "tests/bytecode/compile_helpers.h"

namespace ilmr {
namespace {

using F = CompiledTask::Failure;

std::unique_ptr<CompiledTask> Pipe(const std::string& text, CompileOptions o, SourceManager& sm,
                                   DiagnosticEngine& d) {
  return CompileTask(sm.Add("t.ilmr", text), o, sm, d);
}

TEST(Pipeline, ProgramStageGivesAVerifiedProgramAndKeepsTheTree) {
  SourceManager sm;
  DiagnosticEngine d;
  auto t = Pipe("speed(0.3)\ng = goahead(1)\n", testing::StdlibOptions(), sm, d);
  ASSERT_TRUE(t->ok()) << t->error;
  ASSERT_TRUE(t->program.has_value());
  EXPECT_EQ(t->program->sites.size(), 2u);
  EXPECT_EQ(t->source.ast.main.blocks.size(), 1u);
  EXPECT_EQ(t->source.check.variables, std::vector<std::string>{"g"});
  EXPECT_EQ(t->setup->model.name, "moro");
}

TEST(Pipeline, CheckStageStopsBeforeLowering) {
  SourceManager sm;
  DiagnosticEngine d;
  CompileOptions o = testing::StdlibOptions();
  o.stage = Stage::Check;
  auto t = Pipe("g = goahead(1)\n", o, sm, d);
  EXPECT_TRUE(t->ok());
  EXPECT_TRUE(t->source.checked);
  EXPECT_FALSE(t->program.has_value());
}

TEST(Pipeline, SyntaxErrorsStopTheCheckUnlessAsked) {
  const std::string text = "goahead(\nspeed(9)\n";
  for (bool go_on : {false, true}) {
    SourceManager sm;
    DiagnosticEngine d;
    CompileOptions o;
    o.check_after_syntax_errors = go_on;
    auto t = Pipe(text, o, sm, d);
    EXPECT_EQ(t->failure, F::Errors);
    EXPECT_TRUE(t->source.syntax_errors);
    EXPECT_EQ(t->source.checked, go_on);
    bool speed_error = false;
    for (const auto& diag : d.All()) speed_error |= diag.id == DiagId::CheckSpeedAboveMax;
    EXPECT_EQ(speed_error, go_on);
  }
}

TEST(Pipeline, FailuresSayWhichStageStopped) {
  SourceManager sm;
  DiagnosticEngine d;
  EXPECT_EQ(CompileTaskFile("/nonexistent/t.ilmr", {}, sm, d)->failure, F::Io);
  CompileOptions o;
  o.robot = "nosuchrobot";
  EXPECT_EQ(Pipe("speed(0.3)\n", o, sm, d)->failure, F::Robot);
  DiagnosticEngine d2;
  auto bad = Pipe("frobnicate(1)\n", {}, sm, d2);
  EXPECT_EQ(bad->failure, F::Errors);
  EXPECT_FALSE(bad->error.empty());
}

TEST(Pipeline, RobotDirectiveChoosesTheModel) {
  SourceManager sm;
  DiagnosticEngine d;
  auto t = Pipe("// robot: workpartner\nspeed(0.3)\n", {}, sm, d);
  ASSERT_TRUE(t->ok()) << t->error;
  EXPECT_EQ(t->setup->model.name, "workpartner");
}

TEST(Pipeline, StagesComposedByHandGiveTheSameProgram) {
  const std::string text = "x = 1\nwhile(x < 3)\nx = x + 1\nendwhile\n";
  SourceManager sm;
  DiagnosticEngine d;
  auto whole = Pipe(text, testing::StdlibOptions(), sm, d);
  ASSERT_TRUE(whole->ok());
  SourceManager sm2;
  DiagnosticEngine d2;
  auto setup = LoadTaskSetup(testing::StdlibOptions(), text, sm2, d2);
  ASSERT_TRUE(setup.has_value());
  CheckedSource src = ParseAndCheck(sm2.Add("t.ilmr", text), *setup, {}, sm2, d2);
  auto p = LowerVerified(src, *setup, sm2);
  ASSERT_TRUE(p) << p.error();
  EXPECT_EQ(WriteImage(*p), WriteImage(*whole->program));
}

}  // namespace
}  // namespace ilmr
