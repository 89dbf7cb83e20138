// The runtime commands' notes carry a registry id (issue 7, item 9): a
// failing command's note, and every other note, ends with ` [RunX]`, so
// ilmr-run's report (why_id, note_ids), the trace's JSON ("id") and the MCP
// server can name it. Scenarios on the simulator, and a scan of the sources
// that fails when a note is built from free text again.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>

#include "grammar/diagnostics.h"
#include "grammar/result.h"
#include "runtime/commands/runtime_env.h"
#include "tests/commands/rig.h"

namespace ilmr::test {
namespace {

namespace fs = std::filesystem;

// The ids of the notes and runtime errors of a run, in order; each must have one.
std::vector<std::string> NoteIds(const Rig& rig) {
  std::vector<std::string> ids;
  for (const Event& e : rig.trace.Events()) {
    if (e.kind != EventKind::CommandNote && e.kind != EventKind::RuntimeError) continue;
    const auto id = e.id;
    EXPECT_TRUE(id.has_value()) << "a note without an id: " << FormatEventText(e);
    if (id) ids.emplace_back(Info(*id).name);
  }
  return ids;
}

bool Has(const std::vector<std::string>& ids, const std::string& id) {
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}

std::string Join(const std::vector<std::string>& ids) {
  std::string out;
  for (const auto& i : ids) out += i + " ";
  return out;
}

TEST(RunIds, CommandsWithoutARobotSaySo) {
  Rig rig("speed(0.3)\ng = goahead(1)\na = actuator(brake,on)\n");
  Vm vm(rig.Registry(), runtime::VmConfigFor(rig.model, nullptr));
  vm.SetTrace(&rig.trace);
  vm.Load(rig.program);
  vm.Run(20);
  vm.SetTrace(nullptr);
  const auto ids = NoteIds(rig);
  ASSERT_EQ(ids.size(), 3u) << Join(ids);
  for (const auto& id : ids) EXPECT_EQ(id, "RunNoRobot");
}

TEST(RunIds, APlanThatCannotBeMadeHasThePlannersId) {
  Rig rig("c = 0\nt = turn(d=90, c=c)\nwait(t)\n");
  ASSERT_TRUE(rig.Run(10)) << rig.Notes();
  EXPECT_EQ(rig.Ok("t"), Outcome::Failed);
  EXPECT_EQ(NoteIds(rig), std::vector<std::string>{"RunPlanZeroCurvature"}) << rig.Notes();
  EXPECT_NE(rig.Notes().find("curvature 0"), std::string::npos) << rig.Notes();
}

TEST(RunIds, FindtargetsFailuresHaveTheirIds) {
  {
    // `user` is described by colour: the scanner cannot see it.
    Rig rig("f = findtarget(scanner,user)\nwait(f)\n");
    ASSERT_TRUE(rig.Run(10)) << rig.Notes();
    EXPECT_EQ(NoteIds(rig), std::vector<std::string>{"RunObjectNeedsCamera"}) << rig.Notes();
  }
  {
    // No door in the open world: it looks, turns once on the spot, fails.
    Rig rig("f = findtarget(scanner,door)\nwait(f)\n");
    ASSERT_TRUE(rig.Run(120)) << rig.Notes();
    EXPECT_EQ(rig.Ok("f"), Outcome::Failed);
    EXPECT_EQ(NoteIds(rig), std::vector<std::string>{"RunTargetNotFound"}) << rig.Notes();
  }
}

TEST(RunIds, ObstacleAvoidancesNotesHaveTheirIds) {
  Rig rig("obsavoid(stop)\ng = goahead(6)\nwait(g)\n");
  SourceManager sm;
  DiagnosticEngine diags;
  sim::World w =
      sim::ParseWorld(sm, sm.Add("w.world", "name w\nstart 0 0 0\nwall 4 -3 4 3\n"), diags);
  rig.model.stall_timeout = 3;
  rig.Rebuild(std::make_unique<sim::Simulator>(w, rig.model, sim::SimConfig{.seed = 1}));
  ASSERT_TRUE(rig.Run(30)) << rig.Notes();
  const auto ids = NoteIds(rig);
  EXPECT_TRUE(Has(ids, "RunObstacleAhead")) << rig.Notes();
  EXPECT_EQ(ids.back(), "RunMovementStalled") << rig.Notes();
}

// The notes no scenario above reaches (a device that never answers, a robot
// that refuses a request, a path follower that loses its path, ...), formed
// as their emitters form them: every placeholder of the template filled
// (a wrong count would throw at run time) and the id at the end.
TEST(RunIds, EveryCommandNoteFormatsWithItsEmittersArguments) {
  using runtime::NoteWithId;
  using runtime::Refusal;
  const std::pair<DiagId, Error> cases[] = {
      {DiagId::RunSensorNoReading, Refusal(DiagId::RunSensorNoReading, "inductive", 10.0)},
      {DiagId::RunInitTimeout, Refusal(DiagId::RunInitTimeout, "a navigation fix", 10.0)},
      {DiagId::RunTargetNoRoom,
       Refusal(DiagId::RunTargetNoRoom, "door", "an obstacle 0.35 m ahead")},
      {DiagId::RunNoSuchObject, Refusal(DiagId::RunNoSuchObject, std::string_view("chair"))},
      {DiagId::RunRecordNotOpen, Refusal(DiagId::RunRecordNotOpen)},
      {DiagId::RunPathKept,
       Refusal(DiagId::RunPathKept, "lap", size_t{10}, 4.5, "paths/lap.path", "lap")},
      {DiagId::RunPathNotKept, Refusal(DiagId::RunPathNotKept, "lap", "no paths folder")},
      {DiagId::RunPathFileInvalid,
       Refusal(DiagId::RunPathFileInvalid, "paths/lap.path", "not a JSON object")},
      {DiagId::RunMovementHeld, Refusal(DiagId::RunMovementHeld, "the brake is on", "release it")},
      {DiagId::RunLaserNoEcho, Refusal(DiagId::RunLaserNoEcho, "laser", 30.0)},
      {DiagId::RunPathPointNotFinite, Refusal(DiagId::RunPathPointNotFinite)},
      {DiagId::RunSpeedLimited, Refusal(DiagId::RunSpeedLimited, 0.8, 0.3)},
      {DiagId::RunRequestRefused, Refusal(DiagId::RunRequestRefused, std::string("gripper busy"))},
      {DiagId::RunFollowFailed,
       NoteWithId(DiagId::RunFollowFailed,
                  Error("the robot is 1.20 m from its path (more than 1.00 m); stopped"))},
      {DiagId::RunObstacleOnDetour, RunError(DiagId::RunObstacleOnDetour, 0.8)},
      {DiagId::RunDetourLost, RunError(DiagId::RunDetourLost, "the robot is 1.20 m from its path")},
      {DiagId::RunMoveNotFinite, RunError(DiagId::RunMoveNotFinite, "distance")},
      {DiagId::RunNoTargetVariable, RunError(DiagId::RunNoTargetVariable)},
      {DiagId::RunTargetNoPose, RunError(DiagId::RunTargetNoPose)},
      {DiagId::RunPathUnknown, RunError(DiagId::RunPathUnknown, "p1")},
      {DiagId::RunApproachNoTarget,
       RunError(DiagId::RunApproachNoTarget, "the robot does not see `door`")},
      {DiagId::RunApproachNotFacing, RunError(DiagId::RunApproachNotFacing, 140.0)},
      {DiagId::RunTurnBacksUp, RunError(DiagId::RunTurnBacksUp, "right", 0.4, 0.3)},
      {DiagId::RunNoWayHome,
       RunError(DiagId::RunNoWayHome, "the robot has not moved since the run started")},
      // A message with no id of its own is wrapped in the caller's.
      {DiagId::RunNoPath, NoteWithId(DiagId::RunNoPath, Error("free text"))},
      // A motion-layer error that already has its id keeps it.
      {DiagId::RunValueOutOfRange,
       NoteWithId(DiagId::RunNoPath,
                  Refusal(DiagId::RunValueOutOfRange, "followtarget distance", -1, 0, "inf"))},
  };
  for (const auto& [id, e] : cases) {
    EXPECT_EQ(e.id, id) << e.message;
    EXPECT_EQ(e.message.find("{}"), std::string::npos) << e.message;
  }
  EXPECT_EQ(ErrorText(Refusal(DiagId::RunSpeedLimited, 0.8, 0.3)),
            "speed 0.80 m/s is limited to 0.30 m/s in this mode [RunSpeedLimited]");
}

// The sources: a note or a command failure is never free text (a string
// literal or a bare fmt::format) in vm/, runtime/ (the planner, the
// avoidance) or runtime/commands/; it is built as an Error with its id
// (RunError / Refusal / FaultNote / NoteWithId), or passes on one that
// already has its id (a SensorFault, a Verdict's).
TEST(RunIds, NoFreeTextNotesInTheSources) {
  const std::regex free_text(R"((Note|Fail|Refuse)\(\s*(ctx,\s*)?(\*?env,\s*)?(fmt::format|")|)"
                             R"(FiberError\([^,]*,\s*(fmt::format|")|)"
                             R"(Error\{\s*(fmt::format|")|)"
                             R"(detail\s*=\s*(fmt::format|"[^"]*")\s*;)");
  int files = 0;
  for (const char* dir : {"vm", "runtime", "runtime/commands"}) {
    for (const auto& e : fs::directory_iterator(fs::path(ILMR_SOURCE_DIR) / dir)) {
      if (e.path().extension() != ".cpp") continue;
      auto text = ReadFile(e.path().string());
      ASSERT_TRUE(text) << e.path();
      ++files;
      // Events other than runtime errors and notes (a break's "protective
      // stop", a dropped guard's reason) are not failures: only lines near
      // RuntimeError / CommandNote / Note( count.
      std::string line;
      size_t n = 0;
      std::string prev;
      for (size_t at = 0; at <= text->size(); ++at) {
        if (at < text->size() && (*text)[at] != '\n') {
          line += (*text)[at];
          continue;
        }
        ++n;
        std::smatch m;
        if (std::regex_search(line, m, free_text)) {
          const bool detail = m.str(0).rfind("detail", 0) == 0;
          const bool failure_event = prev.find("RuntimeError") != std::string::npos ||
                                     line.find("RuntimeError") != std::string::npos;
          if (!detail || failure_event) {
            ADD_FAILURE() << e.path().filename().string() << ":" << n
                          << ": free-text run-time message: " << line;
          }
        }
        prev = line;
        line.clear();
      }
    }
  }
  EXPECT_GE(files, 8);
}

}  // namespace
}  // namespace ilmr::test
