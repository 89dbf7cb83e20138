// Commands read their arguments by the catalog's parameter names (issue 8,
// item 8), and each is registered by one row. Every form of every runtime
// command runs here on the simulator and must read only parameters of the
// form its call matched (a rename in the catalog under a command that still
// reads the old name notes RunParamNotInForm, and these tests fail); no
// command reads by position (so reordering forms or parameters cannot change
// what it reads); every catalog command the runtime implements has exactly
// one factory row.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "../common/source_files.h"
#include "tests/commands/rig.h"

namespace ilmr::test {
namespace {

namespace fs = std::filesystem;

bool RuntimeImplements(const CommandSpec& c) {
  return !c.statement && !c.vm_handled;
}

TEST(Registry, EachRuntimeCommandOfTheCatalogHasOneRow) {
  const std::vector<CommandId> rows = runtime::RuntimeCommandIds();
  for (const CommandSpec& c : Catalog()) {
    const auto n = std::count(rows.begin(), rows.end(), c.id);
    EXPECT_EQ(n, RuntimeImplements(c) ? 1 : 0) << c.name;
  }
  for (CommandId id : rows) EXPECT_TRUE(RuntimeImplements(Spec(id))) << Spec(id).name;
}

TEST(ArgNames, EachParameterHasANameUniqueInItsForm) {
  for (const CommandSpec& c : Catalog()) {
    for (const FormSpec& f : c.forms) {
      std::set<std::string_view> seen;
      for (const ParamSpec& p : f.params) {
        EXPECT_FALSE(ReadName(p).empty()) << f.syntax;
        EXPECT_TRUE(seen.insert(ReadName(p)).second) << f.syntax << ": " << ReadName(p);
        EXPECT_EQ(FindParam(f, ReadName(p)), static_cast<uint8_t>(&p - f.params.data()));
      }
    }
  }
  // The key when there is one, else the name.
  const FormSpec& exact = Spec(CommandId::Turn).forms[0];
  EXPECT_EQ(ReadName(exact.params[0]), "d");
  EXPECT_FALSE(FindParam(exact, "angle").has_value());
  EXPECT_TRUE(AnyFormHas(Spec(CommandId::Turn), "side"));
  EXPECT_FALSE(AnyFormHas(Spec(CommandId::Turn), "x"));
}

// One call at least of every form of every runtime command (robot, source).
struct Sample {
  const char* robot;
  const char* source;
};
const Sample kSamples[] = {
    {"workpartner", "m = movemode(wheels)\nwait(m)\n"},
    {"moro", "m = locmode(odo)\nwait(m)\n"},
    {"moro", "speed(0.5)\ng = goahead(2)\nspeed(0.3,w)\nwait(g)\n"},
    {"moro", "p = bodypose(r=0, p=0, rc=0.1)\nwait(p)\n"},
    {"moro", "locate(1,2,90)\nv = locate(y)\nwait(v)\n"},
    {"moro", "advancestop(0.5)\ng = goahead(2)\nwait(g)\n"},
    {"moro", "obsavoid(on)\nuse(goalpos)\ng = goahead(1)\nwait(g)\n"},
    {"moro", "record(p1)\ng = goahead(1)\nwait(g)\nr = record(close)\nwait(r)\n"},
    {"moro", "s = savepos(pos1)\nwait(s)\nt = savepos(pos2,laser)\nwait(t)\n"},
    {"moro",
     "c = createpath(p2,0,0,2,0,3,1)\nwait(c)\nf = followpath(p2)\nwait(f)\n"
     "b = followpath(p2,reverse,backwards)\nwait(b)\n"},
    {"moro", "t = turn(d=90, c=0.5)\nwait(t)\n"},
    {"moro", "t = turn(left)\nwait(t)\n"},
    {"moro",
     "locate(0,0,0)\nd = savepos(here)\nwait(d)\nlocate(0,0,90)\nt = turn(here)\nwait(t)\n"},
    {"moro", "f = followwall(left, 1)\nwait(3)\nbreak(followwall)\n"},
    {"moro", "f = followtarget(user, 2)\nwait(3)\nbreak(followtarget)\n"},
    {"moro", "g = gotoxy(2, 1, 45, r)\nwait(g)\nh = gotorelxy(1, 0.5)\nwait(h)\n"},
    {"moro",
     "locate(0,0,0)\ns = savepos(p)\nwait(s)\ng = goahead(2)\nwait(g)\nb = gotoxy(p, r)\nwait(b)\n"
     "c = gotorelxy(p)\nwait(c)\n"},
    {"moro",
     "a = approach(box, 0.5)\nwait(3)\ns = savepos(p)\nwait(s)\nb = approach(p)\nwait(b)\n"},
    {"moro",
     "b = sensor(battery)\nwait(b)\nr = sensor(scanner, 180)\nwait(r)\n"
     "d = sensor(scanner, door, left, forever)\nwait(2)\n"},
    {"moro", "f = findtarget(scanner, box)\nwait(3)\n"},
    {"moro", "a = actuator(brake, on)\nwait(a)\nm = manipulate(take)\nwait(2)\n"},
    {"moro", "init(navi)\ninit()\n"},
};

constexpr double kSampleSeconds = 12;

std::string Key(const CallSite& site) {
  const CommandSpec& spec = Spec(site.command);
  return fmt::format("{}: {}", spec.name, spec.forms[site.form].syntax);
}

TEST(ArgNames, EveryFormOfEveryRuntimeCommandHasASample) {
  std::set<std::string> covered;
  for (const Sample& s : kSamples) {
    Rig rig(s.source, s.robot);
    for (const CallSite& site : rig.program.sites) covered.insert(Key(site));
  }
  for (const CommandSpec& c : Catalog()) {
    if (!RuntimeImplements(c)) continue;
    for (const FormSpec& f : c.forms) {
      EXPECT_TRUE(covered.count(fmt::format("{}: {}", c.name, f.syntax)))
          << "no sample runs `" << f.syntax << "`; add one to kSamples";
    }
  }
}

// Each sample's commands read only parameters of the forms they matched.
TEST(ArgNames, EveryFormReadsOnlyItsOwnParameters) {
  for (const Sample& s : kSamples) {
    Rig rig(s.source, s.robot);
    rig.Run(kSampleSeconds);
    EXPECT_GT(rig.Count(EventKind::CommandStarted), 0) << s.source;
    EXPECT_EQ(rig.Notes().find("[RunParamNotInForm]"), std::string::npos) << s.source << "\n"
                                                                          << rig.Notes();
  }
}

// A command that reads what the test tells it to, and records what it got.
struct Probe {
  std::vector<std::string> names;                    // read with Arg()
  std::vector<std::string> forms;                    // asked with FormHas()
  std::map<std::string, std::optional<double>> got;  // nullopt: Arg() gave null
  std::map<std::string, bool> has;
};

class ProbeCommand : public Command {
 public:
  explicit ProbeCommand(Probe& p) : p_(p) {}
  CommandStatus Start(CommandContext& ctx) override {
    for (const auto& n : p_.names) {
      const ArgValue* a = ctx.Arg(n);
      p_.got[n] = a != nullptr ? std::optional<double>(a->number) : std::nullopt;
    }
    for (const auto& f : p_.forms) p_.has[f] = ctx.FormHas(f);
    return CommandStatus::Done;
  }
  CommandStatus Tick(CommandContext&) override { return CommandStatus::Done; }
  void Halt(CommandContext&) override {}

 private:
  Probe& p_;
};

TEST(ArgNames, ANameTheMatchedFormLacksIsNotedNotReadSilently) {
  Probe probe{{"c", "d", "x", "angle"}, {"side", "target", "nonsense"}, {}, {}};
  Rig rig("t = turn(c=0.5, d=90)\n");
  rig.Registry().Register(CommandId::Turn, [&probe](const CallSite&) {
    return std::unique_ptr<Command>(new ProbeCommand(probe));
  });
  rig.Run(1);
  // By name, whatever order they were written or listed in.
  EXPECT_EQ(probe.got["c"], 0.5);
  EXPECT_EQ(probe.got["d"], 90);
  EXPECT_EQ(probe.got["x"], std::nullopt);
  EXPECT_EQ(probe.got["angle"], std::nullopt);  // the docs' name; the key `d` is what is read
  EXPECT_FALSE(probe.has["side"]);
  EXPECT_FALSE(probe.has["target"]);
  const std::string notes = rig.Notes();
  // `x`, `angle` (not in the form) and `nonsense` (in no form of turn): three notes.
  size_t count = 0;
  for (size_t at = notes.find("[RunParamNotInForm]"); at != std::string::npos;
       at = notes.find("[RunParamNotInForm]", at + 1))
    ++count;
  EXPECT_EQ(count, 3u) << notes;
  EXPECT_NE(notes.find("`turn` read its argument `x`, which its form `turn(d=angle, c=curvature)`"),
            std::string::npos)
      << notes;
}

TEST(ArgNames, TheFormIsKnownByItsParameters) {
  Probe probe{{}, {"side", "target", "d"}, {}, {}};
  Rig rig("t = turn(left)\n");
  rig.Registry().Register(CommandId::Turn, [&probe](const CallSite&) {
    return std::unique_ptr<Command>(new ProbeCommand(probe));
  });
  rig.Run(1);
  EXPECT_TRUE(probe.has["side"]);
  EXPECT_FALSE(probe.has["target"]);
  EXPECT_FALSE(probe.has["d"]);
  EXPECT_EQ(rig.Notes(), "");
}

// Reading by position would make a reordered catalog change behaviour
// without a test failing: no command file reads a form index, a parameter
// index or the call site's raw arguments.
TEST(ArgNames, NoCommandReadsItsArgumentsByPosition) {
  const std::regex positional(
      R"(\.form\b|\bArg\(\s*(ctx,\s*)?\d|\.param\b|Site\(\)\.args|\bArgs\(\))");
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(SourceDir() / "runtime/commands")) {
    const std::string text = ReadText(e.path());
    std::smatch m;
    if (std::regex_search(text, m, positional))
      found.push_back(e.path().filename().string() + ": " + m.str());
  }
  EXPECT_EQ(found, std::vector<std::string>{})
      << "read arguments by the catalog's names (runtime/commands/args.h)";
}

}  // namespace
}  // namespace ilmr::test
