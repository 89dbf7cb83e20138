// The small vocabularies have one source each (issue 16): the ASCII case
// fold (grammar/ascii.h), the pose, π and the angle wrap
// (grammar/geometry.h), the default robot and world (model/robot_model.h,
// simulator/world.h), the command loop's rate (grammar/limits.h) and the
// catalog's "handled by the VM" / "ends at once" columns, and the names of
// each small enum (grammar/enum_names.h). Each test reads
// the product's sources and fails when a second spelling appears, naming
// the file, so a drift is caught where it is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "../common/source_files.h"
#include "bytecode/program.h"
#include "frontend/ast.h"
#include "grammar/ascii.h"
#include "grammar/command_catalog.h"
#include "grammar/diagnostics.h"
#include "grammar/enum_names.h"
#include "grammar/geometry.h"
#include "grammar/limits.h"
#include "hal/hal.h"
#include "model/robot_model.h"
#include "runtime/avoidance.h"
#include "simulator/simulator.h"
#include "tools/live/live_session.h"
#include "tools/lsp/document.h"
#include "vm/vm.h"

namespace ilmr {
namespace {

namespace fs = std::filesystem;

// The product's C++ sources (not tests, benchmarks or generated files),
// relative to the source dir.
std::vector<std::string> ProductSources() {
  std::vector<std::string> out;
  for (const char* dir : {"grammar", "model", "hal", "frontend", "bytecode", "vm", "runtime",
                          "simulator", "ros2", "host", "tools", "docs/gen"}) {
    for (const auto& e : fs::recursive_directory_iterator(test::SourceDir() / dir)) {
      const std::string ext = e.path().extension().string();
      if (ext == ".cpp" || ext == ".h") {
        out.push_back(fs::relative(e.path(), test::SourceDir()).generic_string());
      }
    }
  }
  return out;
}

// The files (other than `allowed`) whose text matches `pattern`.
std::vector<std::string> FilesMatching(const std::regex& pattern,
                                       const std::set<std::string>& allowed) {
  std::vector<std::string> out;
  for (const std::string& f : ProductSources()) {
    if (allowed.count(f)) continue;
    if (std::regex_search(test::ReadText(test::SourceDir() / f), pattern)) out.push_back(f);
  }
  return out;
}

using Files = std::vector<std::string>;

TEST(Vocabulary, TheSourcesAreFound) {
  const auto files = ProductSources();
  EXPECT_GT(files.size(), 100u);
  EXPECT_NE(std::find(files.begin(), files.end(), "grammar/ascii.h"), files.end());
}

TEST(Vocabulary, OneAsciiCaseFold) {
  EXPECT_EQ(AsciiLower("GoAhead_2(X)"), "goahead_2(x)");
  EXPECT_EQ(AsciiLower("\xc3\x84"), "\xc3\x84");  // bytes past ASCII stay as they are
  EXPECT_TRUE(EqualsIgnoreCase("EndWhile", "endwhile"));
  EXPECT_FALSE(EqualsIgnoreCase("endif", "endiff"));
  EXPECT_EQ(FilesMatching(std::regex(R"(\btolower\b)"), {}), Files{})
      << "a locale-dependent or second lower-case helper; use grammar/ascii.h";
}

TEST(Vocabulary, OnePoseOnePiOneWrap) {
  EXPECT_DOUBLE_EQ(WrapAngle(3 * kPi / 2), -kPi / 2);
  EXPECT_DOUBLE_EQ(WrapAngle(-kPi), kPi);
  EXPECT_DOUBLE_EQ(Rad2Deg(kPi), 180);
  EXPECT_DOUBLE_EQ(Deg2Rad(90), kPi / 2);
  EXPECT_EQ(FilesMatching(std::regex(R"(3\.14159|\bM_PI\b|numbers::pi\b)"), {"grammar/geometry.h"}),
            Files{})
      << "π spelled again; use kPi (grammar/geometry.h)";
  EXPECT_EQ(FilesMatching(std::regex(R"(struct Pose2?\s*\{)"), {"grammar/geometry.h"}), Files{})
      << "a second pose struct";
  EXPECT_EQ(FilesMatching(std::regex(R"(double\s+Wrap\w*\s*\(\s*double)"), {"grammar/geometry.h"}),
            Files{})
      << "a second angle wrap";
  EXPECT_EQ(FilesMatching(std::regex(R"(180(\.0)? / 3\.|kDegPerRad = )"), {"grammar/geometry.h"}),
            Files{});
  // One pair of frame transforms.
  const Pose a{1, 2, kPi / 2};
  const Pose c = FromFrame(a, {1, 0, 0});
  EXPECT_NEAR(c.x, 1, 1e-12);
  EXPECT_NEAR(c.y, 3, 1e-12);
  const Pose back = ToFrame(a, c);
  EXPECT_NEAR(back.x, 1, 1e-12);
  EXPECT_NEAR(back.y, 0, 1e-12);
  const Pose id = FromFrame(a, Inverse(a));
  EXPECT_NEAR(id.x, 0, 1e-12);
  EXPECT_NEAR(id.y, 0, 1e-12);
  EXPECT_NEAR(id.h, 0, 1e-12);
  EXPECT_EQ(FilesMatching(std::regex(R"(Pose2?\s+(Compose|Invert|Inverse|FromFrame|ToFrame)\s*\()"),
                          {"grammar/geometry.h"}),
            Files{})
      << "a second frame transform; use FromFrame / ToFrame / Inverse (grammar/geometry.h)";
}

TEST(Vocabulary, OneDefaultRobotAndWorld) {
  EXPECT_EQ(FilesMatching(std::regex(R"("moro")"), {"model/robot_model.h"}), Files{})
      << "the default robot spelled again; use kDefaultRobot";
  EXPECT_EQ(FilesMatching(std::regex(R"(= "open"|"open"\))"), {"simulator/world.h"}), Files{})
      << "the default world spelled again; use sim::kDefaultWorld";
  EXPECT_EQ(FilesMatching(std::regex(R"(moro, workpartner|open, office)"), {}), Files{})
      << "a hand-written list of bundled robots or worlds; read BundledRobotNames()";
}

// BAD-INPUTS T-10: a wall-clock jump (NTP) has no effect because every
// timeout, age and pacing deadline uses the monotonic (steady_clock) or the
// virtual clock. The wall-clock reads are the stamp ros2 writes into
// outgoing ROS headers (ROS's convention) and the start time a run journal
// records for people (tools/run/journal.cpp, H-14); neither times anything.
TEST(Vocabulary, NothingIsTimedByTheWallClock) {
  EXPECT_EQ(FilesMatching(std::regex(R"(system_clock|high_resolution_clock|gettimeofday|)"
                                     R"(CLOCK_REALTIME|\btime\(nullptr\)|std::time\()"),
                          {"ros2/convert.cpp", "ros2/convert.h", "tools/run/journal.cpp"}),
            Files{})
      << "a wall-clock read; time with steady_clock or the virtual clock";
}

TEST(Vocabulary, OneTickRate) {
  EXPECT_EQ(limits::kTickHz, 100);
  EXPECT_EQ(FilesMatching(std::regex(R"(tick_hz = 100\b|tick = 0\.01\b)"), {}), Files{})
      << "the command loop's rate spelled again; use limits::kTickHz";
}

// The columns agree with the rest of the row: what the VM runs itself never
// takes the movement lock and is no parser statement; what ends at once is
// run by the VM and holds no cursor.
TEST(Vocabulary, CatalogSaysWhatTheVmRunsAndWhatEndsAtOnce) {
  std::set<std::string_view> vm, at_once;
  for (const CommandSpec& c : Catalog()) {
    if (c.vm_handled) {
      vm.insert(c.name);
      EXPECT_FALSE(c.movement) << c.name;
      EXPECT_FALSE(c.statement) << c.name;
    }
    if (c.ends_at_once) {
      at_once.insert(c.name);
      EXPECT_TRUE(c.vm_handled) << c.name;
      EXPECT_FALSE(c.blocks_cursor) << c.name;
    }
  }
  EXPECT_EQ(vm, (std::set<std::string_view>{"wait", "break", "stop", "cont", "clear"}));
  EXPECT_EQ(at_once, (std::set<std::string_view>{"break", "stop", "cont", "clear"}));
  EXPECT_EQ(FilesMatching(std::regex(R"(kVmHandled|CommandId::Cont \|\|)"), {}), Files{})
      << "a second list of VM-handled or ends-at-once commands";
}

// Each enum's names come from the X-macro list that makes the enum, so a
// table cannot miss a value; these check that the names are usable both
// ways: none empty, none twice, each read back to its value.
template <typename E, size_t N>
void ExpectNamesReadBack(const std::string_view (&names)[N], std::string_view what) {
  std::set<std::string_view> seen;
  for (size_t i = 0; i < N; ++i) {
    const auto v = static_cast<E>(i);
    EXPECT_FALSE(names[i].empty()) << what << " value " << i;
    EXPECT_TRUE(seen.insert(names[i]).second) << what << ": `" << names[i] << "` twice";
    EXPECT_EQ(NameIn(names, v), names[i]);
    EXPECT_EQ(ValueNamed<E>(names, names[i]), std::optional<E>(v)) << what << " " << names[i];
  }
  EXPECT_EQ(NameIn(names, static_cast<E>(N)), "?") << what;
  EXPECT_EQ(ValueNamed<E>(names, "no such name"), std::nullopt) << what;
}

TEST(Vocabulary, EachEnumsNamesAreOneTableReadBothWays) {
  ExpectNamesReadBack<Severity>(kSeverityNames, "Severity");
  ExpectNamesReadBack<CommandCategory>(kCategoryNames, "CommandCategory");
  ExpectNamesReadBack<Outcome>(kOutcomeNames, "Outcome");
  ExpectNamesReadBack<BlockKind>(kBlockKindNames, "BlockKind");
  ExpectNamesReadBack<CommandState>(kCommandStateNames, "CommandState");
  ExpectNamesReadBack<BinOp>(kBinOpSpellings, "BinOp");
  ExpectNamesReadBack<hal::RequestKind>(hal::kRequestKindNames, "RequestKind");
  ExpectNamesReadBack<hal::LocMode>(hal::kLocModeNames, "LocMode");
  ExpectNamesReadBack<hal::SensorId>(hal::kSensorNames, "SensorId");
  ExpectNamesReadBack<VehicleKind>(kVehicleKindNames, "VehicleKind");
  ExpectNamesReadBack<DeviceKind>(kDeviceKindNames, "DeviceKind");
  ExpectNamesReadBack<sim::SimEvent::Kind>(sim::SimEvent::kKindNames, "SimEvent::Kind");
  ExpectNamesReadBack<motion::AvoidanceBehaviour::State>(motion::AvoidanceBehaviour::kStateNames,
                                                         "AvoidanceBehaviour::State");
  ExpectNamesReadBack<lsp::PositionEncoding>(lsp::kEncodingNames, "PositionEncoding");
  ExpectNamesReadBack<LineStatus>(kLineStatusNames, "LineStatus");
  // The values the trace and the `ok` field print are the enum's order.
  EXPECT_EQ(static_cast<int>(Outcome::Failed), 3);
  EXPECT_EQ(SeverityName(Severity::Warning), "warning");
  EXPECT_EQ(NameIn(hal::kSensorNames, hal::SensorId::NavFix), "navigation");
  EXPECT_EQ(ValueNamed<hal::LocMode>(hal::kLocModeNames, "gps"), hal::LocMode::Gps);
  // The comparisons come last (IsComparison tests `>= Lt`).
  EXPECT_EQ(NameIn(kBinOpSpellings, BinOp::Lt), "<");
  EXPECT_EQ(static_cast<size_t>(BinOp::Ne) + 1, std::size(kBinOpSpellings));
}

// A `switch` that returns a name for each case is a second spelling of a
// vocabulary: use an X-macro list and its table (grammar/enum_names.h).
TEST(Vocabulary, NoSwitchSpellsAnEnumsNames) {
  EXPECT_EQ(FilesMatching(std::regex(R"(case [A-Za-z_:]+:\s*return "[a-z_\-]+";)"), {}), Files{})
      << "an enum's names spelled in a switch; use an X-macro list (grammar/enum_names.h)";
  EXPECT_EQ(FilesMatching(std::regex(R"("utf-8" : "utf-16"|== "utf-8"|"error", "warning", "note"|)"
                                     R"("accepted", "held", "rejected")"),
                          {}),
            Files{})
      << "a vocabulary's names spelled a second time; read its table";
}

}  // namespace
}  // namespace ilmr
