// Golden traces of the seed's figures, from source text: Parse → Check →
// Lower (bytecode/compile.h) → run on the VM with scripted doubles. Each
// scenario's script says what the fake world does (how far movements go, when
// sensors report); the whole text trace is compared with
// tests/vm/golden/<name>.trace (ILMR_UPDATE_GOLDEN=1 rewrites). Beside the
// golden text each test asserts the figure's key facts, so a wrong golden
// file cannot hide a broken rule.
#include "tests/vm/golden.h"

#include <gtest/gtest.h>

#include <functional>

#include "bytecode/compile.h"
#include "tests/vm/harness.h"

namespace ilmr::test {
namespace {

// `name` is under grammar/examples/valid/, or a path from the source root.
Program CompileExample(const std::string& name) {
  SourceManager sm;
  DiagnosticEngine diags;
  CompileOptions opt;
  opt.skill_dirs = {std::string(ILMR_SOURCE_DIR) + "/stdlib_skills"};
  std::string dir = name.find('/') == std::string::npos ? "/grammar/examples/valid/" : "/";
  auto r = CompileFile(std::string(ILMR_SOURCE_DIR) + dir + name, opt, sm, diags);
  std::string text;
  for (const Diagnostic& d : diags.All()) text += FormatText(sm, d) + "\n";
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error()) << "\n" << text;
  return r.ok() ? std::move(r.value()) : Program{};
}

FakeSpec After(uint64_t ticks, double x = 2, double y = 0) {
  FakeSpec s;
  s.report_after = ticks;
  s.pose = {x, y, 0};
  s.has_pose = true;
  return s;
}

FakeSpec Long(double metres) {
  FakeSpec s;
  s.metres = metres;
  return s;
}

// The sites whose source text contains `needle` get `spec`.
void ByTextContaining(Harness& h, const std::string& needle, const FakeSpec& spec) {
  for (const CallSite& s : h.program.sites) {
    const std::string& text = h.program.strings[s.text];
    if (text.find(needle) != std::string::npos) h.script.by_text[text] = spec;
  }
}

std::unique_ptr<Harness> RunExample(const std::string& file,
                                    const std::function<void(Harness&)>& setup,
                                    uint64_t max_ticks) {
  auto h = std::make_unique<Harness>(CompileExample(file));
  h->script.by_name["sensor"] = After(5);
  h->script.by_name["findtarget"] = After(3);
  setup(*h);
  h->Run(max_ticks);
  return h;
}

TEST(GoldenTrace, Figure20BringTwoBoxes) {
  auto h = RunExample(
      "fig20_bring_two_boxes.ilmr",
      [](Harness& hh) {
        FakeSpec battery;
        battery.start_value = 30;  // above lowbattery all task long
        ByTextContaining(hh, "sensor(battery)", battery);
        // The first followwall is broken when the door is found; the second
        // (no break in the figure) ends by itself.
        ByTextContaining(hh, "followwall(middle)", Long(2));
        ByTextContaining(hh, "sensor(scanner,door,left", After(5));
      },
      5000);
  EXPECT_TRUE(h->vm->Finished());
  EXPECT_EQ(h->Value("turns"), 2);
  EXPECT_EQ(h->Count(EventKind::GuardDropped), 1);  // the battery watch
  EXPECT_EQ(h->Count(EventKind::Priority), 0);
  ExpectGolden("fig20_bring_two_boxes", h->Text());
}

TEST(GoldenTrace, Figure20BatteryLowTakesPriority) {
  auto h = RunExample(
      "fig20_bring_two_boxes.ilmr",
      [](Harness& hh) {
        FakeSpec battery;
        battery.start_value = 30;
        battery.report_tick = 60;
        battery.value = 22;
        ByTextContaining(hh, "sensor(battery)", battery);
        // The first followwall is broken when the door is found; the second
        // (no break in the figure) ends by itself.
        ByTextContaining(hh, "followwall(middle)", Long(2));
        ByTextContaining(hh, "sensor(scanner,door,left", After(5));
      },
      5000);
  EXPECT_TRUE(h->vm->Finished());
  EXPECT_EQ(h->TickOf(EventKind::Priority), 60u);
  EXPECT_LT(h->Value("turns"), 2);  // the loop was ended
  ExpectGolden("fig20_battery_priority", h->Text());
}

void Figure27World(Harness& hh) {
  // A door every 30 ticks of looking (each sensor start finds the next one).
  ByTextContaining(hh, "sensor(scanner,door,left)", After(30, 3, 1));
  ByTextContaining(hh, "followwall(middle)", Long(100));
  // One reading at its start, as the runtime's sensor(battery) gives: 30 V.
  FakeSpec battery;
  battery.start_value = 30;
  battery.report_after = 1;
  battery.value = 30;
  ByTextContaining(hh, "sensor(battery)", battery);
}

// Figure 27 as written in grammar/examples/valid/: the `if(doors == 5)` in
// the loop body is dropped at the end of iterations 1-4 (nothing else pending
// in the iteration once its clap is over) and fires in the fifth, which ends
// followwall and the loop with everything inside it; gotoxy(door) then gets
// the lock, and the task ends after the bow with the battery watch dropped.
TEST(GoldenTrace, Figure27AsWritten) {
  auto h = RunExample("fig27_concurrent_doors.ilmr", Figure27World, 3000);
  EXPECT_TRUE(h->vm->Finished());
  EXPECT_FALSE(h->vm->Stalled());
  EXPECT_EQ(h->Value("doors"), 5);
  EXPECT_EQ(h->Var("loop").Ok(), Outcome::Broken);
  EXPECT_EQ(h->Var("dist").Ok(), Outcome::Broken);
  EXPECT_EQ(h->Count(EventKind::CommandStarted, "sensor"), 6);  // five doors and the battery
  EXPECT_EQ(h->Count(EventKind::BlockStarted, "clap"), 5);
  EXPECT_EQ(h->Count(EventKind::GuardFired), 2);             // doors == 5 and dist > 10
  EXPECT_EQ(h->Count(EventKind::GuardDropped), 5);           // iterations 1-4, the battery watch
  EXPECT_EQ(h->Count(EventKind::BlockStarted, "shake"), 1);  // past 10 m
  EXPECT_EQ(h->Count(EventKind::BlockStarted, "bow"), 1);
  EXPECT_EQ(h->Count(EventKind::Priority), 0);
  EXPECT_LE(h->TickOf(EventKind::CommandEnded, "followwall"),
            h->TickOf(EventKind::CommandGotLock, "gotoxy"));
  EXPECT_LE(h->TickOf(EventKind::CommandEnded, "gotoxy"),
            h->TickOf(EventKind::BlockStarted, "bow"));
  ExpectGolden("fig27_as_written", h->Text());
}

TEST(GoldenTrace, While455) {
  auto h = RunExample(
      "cmd_while.ilmr",
      [](Harness& hh) {
        ByTextContaining(hh, "followwall(middle)", Long(100));
        ByTextContaining(hh, "sensor(scanner,door,left)", After(20));
      },
      2000);
  EXPECT_TRUE(h->vm->Finished());
  EXPECT_EQ(h->Value("cnt"), 5);
  EXPECT_EQ(h->Var("loop").Ok(), Outcome::Done);
  EXPECT_EQ(h->Count(EventKind::CommandStarted, "sensor"), 5);
  ExpectGolden("while_4_5_5", h->Text());
}

TEST(GoldenTrace, Figure56LoopWithTurn1Turn2) {
  auto h = RunExample(
      "fig56_loop_test.ilmr", [](Harness&) {}, 5000);
  EXPECT_TRUE(h->vm->Finished());
  EXPECT_EQ(h->Value("cnt"), 2);
  EXPECT_EQ(h->Count(EventKind::BlockStarted, "turn1"), 2);
  EXPECT_EQ(h->Count(EventKind::BlockStarted, "turn2"), 2);
  EXPECT_EQ(h->Count(EventKind::CommandStarted, "followpath"), 4);
  ExpectGolden("fig56_loop_test", h->Text());
}

TEST(GoldenTrace, Figure58AbstractTask) {
  auto h = RunExample(
      "fig58_abstract_task.ilmr",
      [](Harness& hh) {
        ByTextContaining(hh, "followwall(left)", Long(100));
        FakeSpec turn;
        turn.linkable = true;
        hh.script.by_name["turn"] = turn;
      },
      3000);
  EXPECT_TRUE(h->vm->Finished());
  EXPECT_EQ(h->Var("dist").Ok(), Outcome::Broken);
  EXPECT_GT(h->Var("dist").Get(Field::Dist), 5);
  EXPECT_GE(h->Count(EventKind::CommandLinked), 1);
  ExpectGolden("fig58_abstract_task", h->Text());
}

}  // namespace
}  // namespace ilmr::test
