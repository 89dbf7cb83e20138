// Robot models fail closed (issue 27 item 4, BAD-INPUTS M-04, M-05, M-07,
// M-10): for every key of the model's key table, on every bundled robot, a
// misspelling or a nan, inf, negative or garbage value gives a model whose
// envelope — max speed, max curvature, accelerations, body pose ranges,
// actuator ranges — is never wider than the valid model's; the model is
// then degraded (with the reason at its line) or, for the geometry,
// refused. "A typo can only make the robot slower (or narrower)".
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "grammar/limits.h"
#include "model/robot_model.h"

namespace ilmr {
namespace {

// What a robot may do: the figures a bad file must never widen.
struct Envelope {
  double max_speed, default_speed, max_curvature, curinc, max_accel, max_decel;
  double roll_min, roll_max, pitch_min, pitch_max, clearance_min, clearance_max;
  std::vector<DeviceSpec> devices;
};

// The simulator's braking limit: the file's, else derived (1.5 × max_accel).
double MaxDecel(const RobotModel& m) {
  auto it = m.parameters.find("max_decel");
  return it != m.parameters.end() ? it->second : 1.5 * m.max_accel;
}

Envelope EnvelopeOf(const RobotModel& m) {
  return {m.max_speed,     m.default_speed, m.max_curvature, m.curinc,         m.max_accel,
          MaxDecel(m),     m.body_roll_min, m.body_roll_max, m.body_pitch_min, m.body_pitch_max,
          m.clearance_min, m.clearance_max, m.devices};
}

bool Within(double lo, double hi, double valid_lo, double valid_hi) {
  return lo <= hi && lo >= valid_lo && hi <= valid_hi;
}

// Every way `got` is wider than `valid`, one line each (empty: none).
std::string Wider(const Envelope& got, const Envelope& valid) {
  std::string out;
  auto at_most = [&](const char* what, double g, double v) {
    if (!(g <= v)) out += fmt::format("{} {} above {}\n", what, g, v);
  };
  at_most("max_speed", got.max_speed, valid.max_speed);
  at_most("default_speed", got.default_speed, valid.default_speed);
  at_most("max_curvature", got.max_curvature, valid.max_curvature);
  at_most("curinc", got.curinc, valid.curinc);
  at_most("max_accel", got.max_accel, valid.max_accel);
  at_most("max_decel", got.max_decel, valid.max_decel);
  auto range = [&](const char* what, double lo, double hi, double vlo, double vhi) {
    if (!Within(lo, hi, vlo, vhi))
      out += fmt::format("{} {}…{} not in {}…{}\n", what, lo, hi, vlo, vhi);
  };
  range("roll", got.roll_min, got.roll_max, valid.roll_min, valid.roll_max);
  range("pitch", got.pitch_min, got.pitch_max, valid.pitch_min, valid.pitch_max);
  range("clearance", got.clearance_min, got.clearance_max, valid.clearance_min,
        valid.clearance_max);
  for (const DeviceSpec& d : got.devices) {
    const DeviceSpec* v = nullptr;
    for (const DeviceSpec& w : valid.devices) v = w.name == d.name ? &w : v;
    if (v == nullptr) {
      out += fmt::format("device {} is new\n", d.name);
    } else {
      range(d.name.c_str(), d.min, d.max, v->min, v->max);
    }
  }
  return out;
}

// How a key's entry is spoiled.
enum class Spoil { Misspelt, Nan, Inf, Negative, Garbage };
constexpr const char* kSpoilNames[] = {"misspelt", "nan", "inf", "negative", "garbage"};

struct Case {
  const ParameterSpec* key;
  Spoil spoil;
};

// The entry that replaces the key's line (or is added before [END]).
std::string SpoiltLine(const ParameterSpec& k, Spoil s) {
  switch (s) {
    case Spoil::Misspelt: {
      // One letter dropped from the middle: `max_sped`.
      std::string n(k.name);
      n.erase(n.size() / 2, 1);
      return n + " 0.5";
    }
    case Spoil::Nan:
      return std::string(k.name) + " nan";
    case Spoil::Inf:
      return std::string(k.name) + " inf";
    case Spoil::Negative:
      return std::string(k.name) + " -1";
    case Spoil::Garbage:
      return std::string(k.name) + " 0.5x";
  }
  return "";
}

// The bundled robot's text with the key's line (by its name or alias)
// replaced by `line`; a key the file does not give gets it before [END].
std::string WithLine(std::string text, const ParameterSpec& k, const std::string& line) {
  for (std::string_view name : {k.name, k.alias}) {
    if (name.empty()) continue;
    std::regex row("(^|\n)" + std::string(name) + "[ \t=][^\n]*");
    if (std::regex_search(text, row)) return std::regex_replace(text, row, "$1" + line);
  }
  const size_t end = text.find("\n[END]");
  return text.insert(end + 1, line + "\n");
}

struct Parsed {
  SourceManager sm;
  DiagnosticEngine diags;
  RobotModel model;
};

std::unique_ptr<Parsed> Parse(const std::string& name, std::string text) {
  auto p = std::make_unique<Parsed>();
  p->model = ParseRobotModel(p->sm, p->sm.Add(name + ".ini", std::move(text)), p->diags);
  return p;
}

// The case as gtest prints it: the key and the spoil, not its bytes.
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.key->name << " " << kSpoilNames[static_cast<int>(c.spoil)];
}

class FailClosed : public testing::TestWithParam<Case> {};

TEST_P(FailClosed, NeverWiderThanTheValidModel) {
  const ParameterSpec& k = *GetParam().key;
  const Spoil spoil = GetParam().spoil;
  const std::string line = SpoiltLine(k, spoil);
  // A negative value some keys allow (a roll, a footprint offset) is a
  // valid edit of the file, not a spoilt one: it is read as written.
  const bool valid_edit = spoil == Spoil::Negative && k.min < 0;
  for (std::string_view robot : BundledRobotNames()) {
    SCOPED_TRACE(fmt::format("{}: `{}`", robot, line));
    const std::string text(*BundledRobotText(robot));
    auto valid = Parse(std::string(robot), text);
    ASSERT_FALSE(valid->model.degraded);
    auto bad = Parse(std::string(robot), WithLine(text, k, line));
    std::string said;
    for (const auto& d : bad->diags.All()) said += FormatText(bad->sm, d) + "\n";
    if (valid_edit) {
      // Unless it contradicts its partner (a max below its min): then it
      // degrades, and narrows.
      EXPECT_FALSE(bad->model.refused) << said;
      if (bad->model.degraded) {
        EXPECT_EQ(Wider(EnvelopeOf(bad->model), EnvelopeOf(valid->model)), "") << said;
      }
      continue;
    }
    if (bad->model.refused) {
      EXPECT_EQ(k.on_bad, OnBad::Refuse) << said;
      EXPECT_TRUE(bad->diags.HasErrors()) << said;
      continue;
    }
    EXPECT_NE(k.on_bad, OnBad::Refuse) << "a geometry key must refuse, not guess\n" << said;
    EXPECT_EQ(Wider(EnvelopeOf(bad->model), EnvelopeOf(valid->model)), "") << said;
    EXPECT_TRUE(bad->model.degraded) << said;
    ASSERT_FALSE(bad->model.reasons.empty()) << said;
    EXPECT_EQ(bad->model.reasons[0].key, k.name) << said;
    EXPECT_LE(bad->model.max_speed, limits::kDegradedMaxSpeed) << said;
    for (const auto& spec : KnownParameters()) {
      const double v = bad->model.*spec.field;
      EXPECT_TRUE(std::isfinite(v) && v >= spec.min && v <= spec.max) << spec.name << " = " << v;
    }
  }
}

std::vector<Case> AllCases() {
  std::vector<Case> out;
  for (const ParameterSpec& k : ModelKeys()) {
    for (Spoil s : {Spoil::Misspelt, Spoil::Nan, Spoil::Inf, Spoil::Negative, Spoil::Garbage})
      out.push_back({&k, s});
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(EveryKey, FailClosed, testing::ValuesIn(AllCases()),
                         [](const testing::TestParamInfo<Case>& p) {
                           return std::string(p.param.key->name) + "_" +
                                  kSpoilNames[static_cast<int>(p.param.spoil)];
                         });

// The table's own promise: every conservative value is within its range
// and no wider than any bundled robot's (at most its value, or for the
// distances kept from things and the slower plant, at least it).
TEST(KeyTable, ConservativeValuesAreNoWiderThanAnyBundledRobots) {
  // What the robot may do: at most each robot's own value.
  const std::string_view at_most[] = {"max_speed", "default_speed", "max_curvature", "curinc",
                                      "max_accel"};
  // Distances kept from things: at least each robot's own value.
  const std::string_view at_least[] = {"followwall_d", "bs_security", "approach_d"};
  for (std::string_view robot : BundledRobotNames()) {
    auto m = Parse(std::string(robot), std::string(*BundledRobotText(robot)));
    for (std::string_view name : at_most) {
      const ParameterSpec& k = *FindKnownParameter(name);
      EXPECT_LE(k.conservative, m->model.*k.field) << robot << " " << name;
    }
    for (std::string_view name : at_least) {
      const ParameterSpec& k = *FindKnownParameter(name);
      EXPECT_GE(k.conservative, m->model.*k.field) << robot << " " << name;
    }
  }
  for (const ParameterSpec& k : ModelKeys()) {
    if (k.on_bad == OnBad::Conservative) {
      EXPECT_GE(k.conservative, k.min) << k.name;
      EXPECT_LE(k.conservative, k.max) << k.name;
    }
  }
}

// The issue's four reproducers on Workpartner.
TEST(FailClosed, TheIssuesWorkpartnerCases) {
  const std::string wp(*BundledRobotText("workpartner"));
  const ParameterSpec& max_speed = *FindModelKey("max_speed");
  auto neg = Parse("workpartner", WithLine(wp, max_speed, "max_speed -0.6"));
  EXPECT_TRUE(neg->model.degraded);
  EXPECT_DOUBLE_EQ(neg->model.max_speed, limits::kDegradedMaxSpeed);
  ASSERT_EQ(neg->diags.All().size(), 1u);
  EXPECT_EQ(neg->diags.All()[0].id, DiagId::ModelValueOutOfRange);

  auto typo = Parse("workpartner", WithLine(wp, max_speed, "max_sped 0.3"));
  EXPECT_TRUE(typo->model.degraded);
  EXPECT_DOUBLE_EQ(typo->model.max_speed, limits::kDegradedMaxSpeed);
  ASSERT_EQ(typo->diags.All().size(), 1u);
  EXPECT_EQ(typo->diags.All()[0].id, DiagId::ModelUnknownParameter);
  EXPECT_NE(typo->diags.All()[0].message.find("did you mean `max_speed`"), std::string::npos);
  EXPECT_EQ(typo->model.reasons.at(0).key, "max_speed");

  // A typo beside the right key still counts: it can only make it slower.
  auto both = Parse("workpartner", WithLine(wp, max_speed, "max_speed 0.6\nmax_sped 0.3"));
  EXPECT_DOUBLE_EQ(both->model.max_speed, limits::kDegradedMaxSpeed);

  std::string rolled = std::regex_replace(wp, std::regex("body_roll_min +-30"), "body_roll_min 5");
  rolled = std::regex_replace(rolled, std::regex("body_roll_max +30"), "body_roll_max 0");
  auto roll = Parse("workpartner", rolled);
  EXPECT_TRUE(roll->model.degraded);
  EXPECT_DOUBLE_EQ(roll->model.body_roll_min, 0);
  EXPECT_DOUBLE_EQ(roll->model.body_roll_max, 0);

  // M-10: a device row with min above max refuses the model.
  auto brake = Parse("workpartner", std::regex_replace(wp, std::regex("\nnavi "),
                                                       "\nbrake 11 1 0 1 actuator\nnavi "));
  EXPECT_TRUE(brake->model.refused);
  ASSERT_TRUE(brake->diags.HasErrors());
  EXPECT_EQ(brake->diags.All()[0].id, DiagId::ModelDeviceRange);
}

// M-04: a zero, negative or non-finite geometry refuses the model at its
// line and column; LoadRobotModel gives no model at all.
TEST(FailClosed, BadGeometryRefusesTheModelAtItsLine) {
  for (const char* line : {"wheelbase 0", "wheelbase -1", "wheelbase nan", "robot_width inf",
                           "wheelbse 0.9", "robot_lenght 1.2", "footprint_offset x"}) {
    SourceManager sm;
    DiagnosticEngine diags;
    const FileId f =
        sm.Add("geo.ini", std::string("[PARAMETERS]\nmax_speed 0.5\n") + line + "\n[END]\n");
    RobotModel m = ParseRobotModel(sm, f, diags);
    EXPECT_TRUE(m.refused) << line;
    ASSERT_EQ(diags.All().size(), 1u) << line;
    EXPECT_EQ(diags.All()[0].id, DiagId::ModelRefused) << line;
    EXPECT_EQ(FormatText(sm, diags.All()[0]).rfind("geo.ini:3:", 0), 0u)
        << FormatText(sm, diags.All()[0]);
  }
  SourceManager sm;
  DiagnosticEngine diags;
  EXPECT_FALSE(LoadRobotModel(ILMR_SOURCE_DIR "/model/models/nonexistent.ini", sm, diags)->refused);
}

// A contradiction collapses a range to one point; a single bad end
// collapses onto its good partner.
TEST(FailClosed, RangesCollapseToOnePointNeverWiden) {
  auto p = Parse("r",
                 "[PARAMETERS]\nbody_pitch_min -10\nbody_pitch_max nan\n"
                 "clearance_min 0.4\nclearance_max 0.2\n[END]\n");
  EXPECT_TRUE(p->model.degraded);
  EXPECT_DOUBLE_EQ(p->model.body_pitch_min, -10);
  EXPECT_DOUBLE_EQ(p->model.body_pitch_max, -10);
  EXPECT_DOUBLE_EQ(p->model.clearance_min, 0.2);
  EXPECT_DOUBLE_EQ(p->model.clearance_max, 0.2);
  EXPECT_EQ(p->model.reasons.size(), 2u);
  EXPECT_EQ(p->model.reasons[0].line, 3u);
}

// An unknown key that matches nothing degrades the model too (M-07), and
// tasks can still read it; default_speed above max_speed contradicts it.
TEST(FailClosed, UnknownKeysAndContradictionsDegrade) {
  auto p = Parse("r", "[PARAMETERS]\nmax_speed 0.6\nflux_capacitor 3\n[END]\n");
  EXPECT_TRUE(p->model.degraded);
  EXPECT_DOUBLE_EQ(p->model.max_speed, limits::kDegradedMaxSpeed);
  EXPECT_EQ(p->model.FindParameter("flux_capacitor"), 3.0);
  auto q = Parse("r", "[PARAMETERS]\nmax_speed 0.6\ndefault_speed 0.7\n[END]\n");
  EXPECT_TRUE(q->model.degraded);
  EXPECT_LE(q->model.default_speed, 0.1);
  auto r = Parse("r", "[PARAMETERS]\nmax_accel 0\n[END]\n");
  EXPECT_TRUE(r->model.degraded);
  EXPECT_DOUBLE_EQ(r->model.max_accel, FindModelKey("max_accel")->conservative);
}

// A bad robot name is no limit: a warning (ModelBadKeyword), not degraded.
TEST(FailClosed, ABadNameIsOnlyAWarning) {
  auto p = Parse("r", "[ROBOT]\nname 3po\n[PARAMETERS]\nmax_speed 0.6\n[END]\n");
  ASSERT_EQ(p->diags.All().size(), 1u);
  EXPECT_EQ(p->diags.All()[0].id, DiagId::ModelBadKeyword);
  EXPECT_FALSE(p->model.degraded);
  EXPECT_DOUBLE_EQ(p->model.max_speed, 0.6);
}

}  // namespace
}  // namespace ilmr
