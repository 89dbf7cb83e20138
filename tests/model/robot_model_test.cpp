// The robot model: the bundled robots load cleanly with the seed's geometry,
// Figure 39 parses in both its forms, every kind of bad line gives its own
// warning at its line with the default kept, and no input crashes.
#include "model/robot_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "grammar/limits.h"

namespace ilmr {
namespace {

// Figure 39 with the text extraction's typos corrected, one row per line.
constexpr std::string_view kFigure39 = R"([SENSORSANDACTUATORS]
gyro 0 -180 180 1
scanner 1 0 30000 361
laser 2 0 30000 1
ptu 3 0 100 2
[OBJECTS]
user yellow 30
side_edge 200 30
[COLORS]
yellow 18
[IDENTIFIERS]
off 0
automatic 1
scanner 2
gps 3
odo 4
rolking 4
wheels 5
parking 6
[PARAMETERS]
max_time_to_search 10
default_speed 0.2
max_speed 0.6
pos_interval 0.5
max_curvature 0.4
curinc 0.8
robot_length 2.2
robot_width 1.0
followwall_d 1.0
bs_security 1.0
[END]
)";

struct Parsed {
  SourceManager sm;
  DiagnosticEngine diags;
  RobotModel model;
  std::string Messages() const {
    std::string out;
    for (const auto& d : diags.All()) out += FormatText(sm, d) + "\n";
    return out;
  }
  // The 1-based line of diagnostic i.
  uint32_t Line(size_t i) const { return sm.Begin(diags.All().at(i).range).line; }
};

std::unique_ptr<Parsed> Parse(std::string_view text, std::string name = "ROBO.INI") {
  auto p = std::make_unique<Parsed>();
  FileId f = p->sm.Add(std::move(name), std::string(text));
  p->model = ParseRobotModel(p->sm, f, p->diags);
  return p;
}

std::unique_ptr<Parsed> Load(std::string_view name) {
  auto p = std::make_unique<Parsed>();
  auto m = LoadRobotModel(name, p->sm, p->diags);
  if (m) p->model = *m;
  return p;
}

// A body of PARAMETERS around one line, so the bad line is line 3.
std::unique_ptr<Parsed> ParseParam(std::string_view line) {
  return Parse("[PARAMETERS]\nmax_speed 0.7\n" + std::string(line) + "\n[END]\n");
}

TEST(BundledModels, AreTheThreeRobots) {
  auto names = BundledRobotNames();
  EXPECT_EQ(names.size(), 3u);
  for (auto n : {"moro", "workpartner", "diffdrive"}) {
    EXPECT_TRUE(BundledRobotText(n).has_value()) << n;
  }
  EXPECT_TRUE(BundledRobotText("MoRo").has_value());
  EXPECT_FALSE(BundledRobotText("r2d2").has_value());
}

TEST(BundledModels, LoadWithoutAnyWarning) {
  for (auto name : BundledRobotNames()) {
    auto p = Load(name);
    EXPECT_EQ(p->diags.All().size(), 0u) << name << "\n" << p->Messages();
    EXPECT_EQ(p->model.name, name);
    EXPECT_EQ(p->model.source, "<bundled>/" + std::string(name) + ".ini");
  }
}

TEST(BundledModels, MoroHasTheSeedsGeometryAndDevices) {
  auto p = Load("moro");
  const RobotModel& m = p->model;
  EXPECT_EQ(m.vehicle, VehicleKind::FrontSteered);
  EXPECT_DOUBLE_EQ(m.robot_length, 1.2);
  EXPECT_DOUBLE_EQ(m.robot_width, 0.6);
  EXPECT_NEAR(m.max_curvature, 1 / 0.75, 0.001);
  EXPECT_DOUBLE_EQ(m.max_speed, 0.8);
  EXPECT_DOUBLE_EQ(m.default_speed, 0.3);
  EXPECT_DOUBLE_EQ(m.link_distance, 0.5);
  ASSERT_NE(m.FindDevice("scanner"), nullptr);
  EXPECT_EQ(m.FindDevice("Scanner")->count, 361);
  EXPECT_EQ(m.FindDeviceById(1), m.FindDevice("scanner"));
  for (auto dev : {"gyro", "laser", "inductive", "battery"}) {
    ASSERT_NE(m.FindDevice(dev), nullptr) << dev;
    EXPECT_TRUE(m.FindDevice(dev)->IsSensor()) << dev;
  }
  ASSERT_NE(m.FindDevice("brake"), nullptr);
  EXPECT_TRUE(m.FindDevice("brake")->IsActuator());
  EXPECT_FALSE(m.FindDevice("brake")->IsSensor());
  EXPECT_DOUBLE_EQ(m.FindDevice("brake")->max, 1);
  ASSERT_NE(m.FindDevice("navi"), nullptr);
  EXPECT_EQ(m.FindDevice("navi")->kind, DeviceKind::Service);
  for (auto obj : {"door", "box", "user", "side_edge", "charger"}) {
    EXPECT_NE(m.FindObject(obj), nullptr) << obj;
  }
  EXPECT_EQ(m.FindObject("door")->params, (std::vector<std::string>{"0.8", "1.2"}));
  for (auto id : {"off", "on", "automatic", "scanner", "gps", "odo"}) {
    EXPECT_TRUE(m.FindIdentifier(id).has_value()) << id;
  }
  EXPECT_EQ(m.FindParameter("LowBattery"), 24.0);
  EXPECT_DOUBLE_EQ(m.low_battery, 24.0);
  // A rigid body: no bodypose.
  EXPECT_DOUBLE_EQ(m.body_roll_max, 0);
}

TEST(BundledModels, WorkpartnerKeepsFigure39AndTheTextsCurvature) {
  auto p = Load("WorkPartner");
  const RobotModel& m = p->model;
  EXPECT_EQ(m.vehicle, VehicleKind::Articulated);
  EXPECT_DOUBLE_EQ(m.max_curvature, 0.25);
  EXPECT_DOUBLE_EQ(m.max_speed, 0.6);
  EXPECT_DOUBLE_EQ(m.default_speed, 0.2);
  EXPECT_DOUBLE_EQ(m.curinc, 0.8);
  EXPECT_DOUBLE_EQ(m.robot_length, 2.2);
  EXPECT_DOUBLE_EQ(m.robot_width, 1.0);
  ASSERT_NE(m.FindDevice("leg1"), nullptr);
  EXPECT_TRUE(m.FindDevice("leg1")->IsActuator());
  EXPECT_LE(m.FindDevice("leg1")->min, 90);
  EXPECT_GE(m.FindDevice("leg1")->max, 90);
  for (auto dev : {"leg2", "leg3", "leg4", "ptu", "laser", "gyro", "scanner"}) {
    EXPECT_NE(m.FindDevice(dev), nullptr) << dev;
  }
  EXPECT_EQ(m.FindDevice("ptu")->count, 2);
  for (auto id : {"wheels", "rolking", "parking"}) {
    EXPECT_TRUE(m.FindIdentifier(id).has_value()) << id;
  }
  EXPECT_EQ(m.FindIdentifier("wheels"), 5.0);
  EXPECT_NE(m.FindObject("user"), nullptr);
  EXPECT_EQ(m.colors.at("yellow"), 18);
  EXPECT_DOUBLE_EQ(m.body_roll_min, -30);
  EXPECT_DOUBLE_EQ(m.clearance_max, 1);
}

TEST(BundledModels, DiffdriveTurnsNearlyOnTheSpot) {
  auto p = Load("diffdrive");
  EXPECT_EQ(p->model.vehicle, VehicleKind::DiffDrive);
  EXPECT_GE(p->model.max_curvature, 5);
  EXPECT_LT(p->model.robot_length, 1);
}

TEST(Figure39, OnePerLineParsesCleanly) {
  auto p = Parse(kFigure39);
  EXPECT_EQ(p->diags.All().size(), 0u) << p->Messages();
  const RobotModel& m = p->model;
  EXPECT_EQ(m.name, "robo");
  ASSERT_EQ(m.devices.size(), 4u);
  EXPECT_EQ(m.devices[1].name, "scanner");
  EXPECT_EQ(m.devices[1].id, 1);
  EXPECT_DOUBLE_EQ(m.devices[1].max, 30000);
  EXPECT_EQ(m.devices[1].count, 361);
  EXPECT_EQ(m.devices[3].kind, DeviceKind::Any);
  ASSERT_EQ(m.objects.size(), 2u);
  EXPECT_EQ(m.objects[0].params, (std::vector<std::string>{"yellow", "30"}));
  EXPECT_EQ(m.identifiers.size(), 8u);
  EXPECT_DOUBLE_EQ(m.max_curvature, 0.4);
  EXPECT_DOUBLE_EQ(m.bs_security, 1.0);
  EXPECT_EQ(m.parameters.size(), 10u);
}

TEST(Figure39, FlattenedOneLineFormGivesTheSameModel) {
  std::string flat(kFigure39);
  for (char& c : flat) {
    if (c == '\n') c = ' ';
  }
  auto a = Parse(kFigure39);
  auto b = Parse(flat);
  EXPECT_EQ(b->diags.All().size(), 0u) << b->Messages();
  EXPECT_EQ(FormatRobotModel(a->model), FormatRobotModel(b->model));
  ASSERT_EQ(b->model.objects.size(), 2u);
  EXPECT_EQ(b->model.objects[1].name, "side_edge");
  EXPECT_EQ(b->model.objects[1].params, (std::vector<std::string>{"200", "30"}));
}

// The typos are reported one by one, and `0.5` where a name belongs is a
// syntax error that rejects the file whole (BAD-INPUTS M-03): the
// conservative defaults apply, not a half-read Figure 39.
TEST(Figure39, TheTextExtractionsTyposAreReportedAndRejectTheFile) {
  // Figure 39 exactly as the seed's text extraction flattens it.
  auto p = Parse(
      "[SENSORSANDACTUATORS] gyro 0 -180 180 1 scanner 1 0 30000 361 laser 2 0 30000 1 ptu 3 0 "
      "100 2 [OBJECTS] user yellow 30 side_edge 200 30 [COLORS] vellow 18 [IDENTIFIERS] off 0 "
      "automatic 1 scanner 2 qps 3 odo 4 rolking 4 wheels 5 parking 6 [PARAMETERS] "
      "max_time_to_search 10 default_speed 0.2 max_speed 0.6 pos interval 0.5 omax_curvature 0.4 "
      "curinc 0.8 robot_length 2.2 robot_width 1.0 followwall_d 1.0 bs_security 1.0 [END]");
  std::vector<DiagId> got;
  for (const auto& d : p->diags.All()) got.push_back(d.id);
  // `pos interval`: an unknown `pos` whose value is no number; `0.5` is no
  // name; `omax_curvature` is unknown (with a did-you-mean).
  std::vector<DiagId> want = {DiagId::ModelUnknownParameter, DiagId::ModelBadNumber,
                              DiagId::ModelBadLine, DiagId::ModelUnknownParameter,
                              DiagId::ModelFileRejected};
  EXPECT_EQ(got, want) << p->Messages();
  EXPECT_NE(p->Messages().find("did you mean `max_curvature`"), std::string::npos);
  EXPECT_TRUE(p->model.degraded);
  EXPECT_EQ(FormatRobotModel(p->model), FormatRobotModel(ConservativeRobotModel()));
  EXPECT_FALSE(p->model.FindIdentifier("qps").has_value());
  EXPECT_DOUBLE_EQ(p->model.max_speed, limits::kDegradedMaxSpeed);
}

// The parser goes on after a bad row (every problem is reported), and the
// file is then rejected whole.
TEST(Syntax, ABadRowInAFlattenedLineSkipsOnlyItselfAndRejectsTheFile) {
  auto p = Parse(
      "[SENSORSANDACTUATORS] gyro 0 -180 180 1 bad 1 2 scanner 1 0 30000 361 worse 5 laser 2 0 "
      "30000 1 [END]");
  ASSERT_EQ(p->diags.All().size(), 3u) << p->Messages();
  EXPECT_EQ(p->diags.All()[0].id, DiagId::ModelBadLine);
  EXPECT_NE(p->diags.All()[0].message.find("`bad 1 2`"), std::string::npos) << p->Messages();
  EXPECT_EQ(p->diags.All()[1].id, DiagId::ModelBadLine);
  EXPECT_NE(p->diags.All()[1].message.find("`worse 5`"), std::string::npos) << p->Messages();
  EXPECT_EQ(p->diags.All()[2].id, DiagId::ModelFileRejected);
  EXPECT_TRUE(p->model.degraded);
}

TEST(Syntax, CommentsCaseAndEqualsSigns) {
  auto p = Parse(
      "; a comment\n# another\n[Parameters] // trailing\nMAX_SPEED = 0.5 ; why\n"
      "Default_Speed, 0.1\n[robot]\nNAME Bob\nvehicle DiffDrive\n[end]\n");
  EXPECT_EQ(p->diags.All().size(), 0u) << p->Messages();
  EXPECT_DOUBLE_EQ(p->model.max_speed, 0.5);
  EXPECT_DOUBLE_EQ(p->model.default_speed, 0.1);
  EXPECT_EQ(p->model.name, "bob");
  EXPECT_EQ(p->model.vehicle, VehicleKind::DiffDrive);
  EXPECT_EQ(p->model.parameters.count("max_speed"), 1u);
}

TEST(Syntax, SensorsAndActuatorsSectionsGiveTheirKind) {
  auto p = Parse("[SENSORS]\nsonar 1 0 5 8\n[ACTUATORS]\narm 2 -10 10\n[END]\n");
  EXPECT_EQ(p->diags.All().size(), 0u) << p->Messages();
  EXPECT_EQ(p->model.FindDevice("sonar")->kind, DeviceKind::Sensor);
  EXPECT_EQ(p->model.FindDevice("arm")->kind, DeviceKind::Actuator);
  EXPECT_EQ(p->model.FindDevice("arm")->count, 1);
}

TEST(Syntax, EveryKnownParameterIsSettableByItsFieldName) {
  for (const auto& spec : KnownParameters()) {
    double v = spec.max;
    std::string first = spec.name == "max_speed" ? "" : "max_speed 10\n";
    auto p = Parse("[PARAMETERS]\n" + first + std::string(spec.name) + " " + fmt::format("{}", v) +
                   "\n[END]\n");
    // min/max pairs set to their top stay ordered only for *_max; skip the check for them.
    if (spec.name.ends_with("_min")) continue;
    EXPECT_EQ(p->diags.All().size(), 0u) << spec.name << "\n" << p->Messages();
    EXPECT_DOUBLE_EQ(p->model.*spec.field, v) << spec.name;
    EXPECT_EQ(p->model.FindParameter(spec.name), v) << spec.name;
  }
}

// M-07: a misspelt key counts as the key it meant, missing: its
// conservative value applies even beside the right key, and the model is
// degraded. The unknown key is still kept for tasks to read.
TEST(BadLines, UnknownParameterIsKeptWithAWarningAndSuggestion) {
  auto p = ParseParam("max_sped 0.5");
  ASSERT_EQ(p->diags.All().size(), 1u) << p->Messages();
  EXPECT_EQ(p->diags.All()[0].id, DiagId::ModelUnknownParameter);
  EXPECT_EQ(p->Line(0), 3u);
  EXPECT_NE(p->diags.All()[0].message.find("did you mean `max_speed`"), std::string::npos);
  EXPECT_EQ(p->model.FindParameter("max_sped"), 0.5);
  EXPECT_DOUBLE_EQ(p->model.max_speed, limits::kDegradedMaxSpeed);
  EXPECT_TRUE(p->model.degraded);
}

struct BadCase {
  const char* name;  // the test's name: ctest lists Values/OutOfRange.…/NAME
  const char* line;
  DiagId id;
};

// gtest prints a case by its line, not its bytes.
void PrintTo(const BadCase& c, std::ostream* os) {
  *os << "`" << c.line << "`";
}

class OutOfRange : public testing::TestWithParam<BadCase> {};

// M-04: the bad value is refused at its line, the key takes its
// conservative value (the key table's), and the degraded model's speed is
// capped: 0.7 becomes 0.2 m/s.
TEST_P(OutOfRange, IsRejectedAtItsLineAndTheConservativeValueTaken) {
  auto p = ParseParam(GetParam().line);
  ASSERT_EQ(p->diags.All().size(), 1u) << p->Messages();
  EXPECT_EQ(p->diags.All()[0].id, GetParam().id) << p->Messages();
  EXPECT_EQ(p->Line(0), 3u);
  EXPECT_TRUE(p->model.degraded);
  const RobotModel defaults;
  const std::string key =
      std::string(GetParam().line).substr(0, std::string(GetParam().line).find(' '));
  for (const char* name : {"max_curvature", "curinc", "max_time_to_search"}) {
    const ParameterSpec& spec = *FindKnownParameter(name);
    EXPECT_DOUBLE_EQ(p->model.*spec.field, key == name ? spec.conservative : defaults.*spec.field)
        << name;
  }
  EXPECT_DOUBLE_EQ(p->model.max_speed, limits::kDegradedMaxSpeed);
}

INSTANTIATE_TEST_SUITE_P(
    Values, OutOfRange,
    testing::Values(BadCase{"ZeroCurvature", "max_curvature 0", DiagId::ModelValueOutOfRange},
                    BadCase{"NegativeCurvature", "max_curvature -1", DiagId::ModelValueOutOfRange},
                    BadCase{"NanCurvature", "max_curvature nan", DiagId::ModelValueOutOfRange},
                    BadCase{"InfiniteCurinc", "curinc inf", DiagId::ModelValueOutOfRange},
                    BadCase{"OverflowingSearchTime", "max_time_to_search 1e999",
                            DiagId::ModelBadNumber},
                    BadCase{"WordForCurinc", "curinc fast", DiagId::ModelBadNumber},
                    BadCase{"TwoDecimalPoints", "curinc 0.8.1", DiagId::ModelBadNumber}),
    [](const testing::TestParamInfo<BadCase>& p) { return std::string(p.param.name); });

struct BadLine {
  const char* name;  // the test's name: ctest lists Lines/SyntaxError.…/NAME
  const char* line;
};

void PrintTo(const BadLine& c, std::ostream* os) {
  *os << c.name;
}

class SyntaxError : public testing::TestWithParam<BadLine> {};

// M-03: no partial merge; the max_speed of 0.7 above the bad line is not used.
TEST_P(SyntaxError, RejectsTheFileWholeAtItsLine) {
  auto p = ParseParam(GetParam().line);
  ASSERT_EQ(p->diags.All().size(), 2u) << p->Messages();
  EXPECT_EQ(p->diags.All()[0].id, DiagId::ModelBadLine) << p->Messages();
  EXPECT_EQ(p->diags.All()[1].id, DiagId::ModelFileRejected) << p->Messages();
  EXPECT_EQ(p->Line(0), 3u);
  EXPECT_EQ(p->Line(1), 3u);
  EXPECT_TRUE(p->model.degraded);
  EXPECT_DOUBLE_EQ(p->model.max_speed, limits::kDegradedMaxSpeed);
}

INSTANTIATE_TEST_SUITE_P(
    Lines, SyntaxError,
    testing::Values(BadLine{"KeyWithoutValue", "curinc"}, BadLine{"DigitBeforeKey", "3curinc 1"},
                    BadLine{"UnclosedSection", "[PARAMETERS"}, BadLine{"ControlBytes", "\x01\x02"}),
    [](const testing::TestParamInfo<BadLine>& p) { return std::string(p.param.name); });

TEST(BadLines, NegativeMaxSpeedTakesTheConservativeValue) {
  auto p = Parse("[PARAMETERS]\nmax_speed -0.8\n[END]\n");
  ASSERT_EQ(p->diags.All().size(), 1u);
  EXPECT_EQ(p->diags.All()[0].id, DiagId::ModelValueOutOfRange);
  EXPECT_EQ(p->Line(0), 2u);
  EXPECT_DOUBLE_EQ(p->model.max_speed, limits::kDegradedMaxSpeed);
  EXPECT_NE(p->diags.All()[0].message.find("assuming 0.2, the conservative value"),
            std::string::npos)
      << p->Messages();
  ASSERT_EQ(p->model.reasons.size(), 1u);
  EXPECT_EQ(p->model.reasons[0].line, 2u);
  EXPECT_EQ(p->model.reasons[0].key, "max_speed");
  EXPECT_EQ(p->model.reasons[0].id, DiagId::ModelValueOutOfRange);
}

// M-05: a contradiction degrades the model: the conservative default_speed.
TEST(BadLines, DefaultSpeedAboveMaxSpeedDegrades) {
  auto p = Parse("[PARAMETERS]\nmax_speed 0.5\ndefault_speed 0.6\n[END]\n");
  ASSERT_EQ(p->diags.All().size(), 1u) << p->Messages();
  EXPECT_EQ(p->diags.All()[0].id, DiagId::ModelValueOutOfRange);
  EXPECT_EQ(p->Line(0), 3u);
  EXPECT_DOUBLE_EQ(p->model.default_speed, 0.1);
  EXPECT_DOUBLE_EQ(p->model.max_speed, limits::kDegradedMaxSpeed);
  EXPECT_TRUE(p->model.degraded);
}

// M-05: a min above its max is a range of one point (the end nearer the
// conservative 0), never the wider defaults.
TEST(BadLines, BodyRangeMinAboveMaxCollapsesToOnePoint) {
  auto p = Parse("[PARAMETERS]\nbody_roll_min 20\nbody_roll_max 10\n[END]\n");
  ASSERT_EQ(p->diags.All().size(), 1u) << p->Messages();
  EXPECT_EQ(p->Line(0), 2u);
  EXPECT_DOUBLE_EQ(p->model.body_roll_min, 10);
  EXPECT_DOUBLE_EQ(p->model.body_roll_max, 10);
  EXPECT_TRUE(p->model.degraded);
}

TEST(BadLines, DeviceRowsProblems) {
  auto p = Parse(
      "[SENSORSANDACTUATORS]\n"
      "gyro 0 -180 180 1\n"
      "sonar 1 5 2 1\n"        // 3: min above max
      "camera 0 0 1 1\n"       // 4: id taken
      "gyro 7 0 1 1\n"         // 5: name twice
      "wheel 8 0 1.x 1\n"      // 6: bad number
      "bigcount 10 0 1 0.5\n"  // 7: count not an integer >= 1
      "[END]\n");
  std::vector<std::pair<DiagId, uint32_t>> got;
  for (size_t i = 0; i < p->diags.All().size(); ++i)
    got.push_back({p->diags.All()[i].id, p->Line(i)});
  std::vector<std::pair<DiagId, uint32_t>> want = {{DiagId::ModelDeviceRange, 3},
                                                   {DiagId::ModelDuplicateDeviceId, 4},
                                                   {DiagId::ModelDuplicateName, 5},
                                                   {DiagId::ModelBadNumber, 6},
                                                   {DiagId::ModelValueOutOfRange, 7}};
  EXPECT_EQ(got, want) << p->Messages();
  // M-10: min above max refuses the model (an error); a bad end collapses
  // onto the other (wheel 0…0).
  EXPECT_TRUE(p->model.refused);
  EXPECT_TRUE(p->diags.HasErrors());
  EXPECT_EQ(p->model.FindDevice("gyro")->id, 7);
  EXPECT_DOUBLE_EQ(p->model.FindDevice("wheel")->max, 0);
  EXPECT_EQ(p->model.FindDevice("bigcount")->count, 1);
  // A row with too few columns is a syntax error: the file is rejected.
  auto s = Parse("[SENSORSANDACTUATORS]\ngyro 0 -180 180 1\nshort 9 1\n[END]\n");
  ASSERT_EQ(s->diags.All().size(), 2u) << s->Messages();
  EXPECT_EQ(s->diags.All()[0].id, DiagId::ModelBadLine);
  EXPECT_EQ(s->Line(0), 3u);
  EXPECT_EQ(s->diags.All()[1].id, DiagId::ModelFileRejected);
  EXPECT_EQ(s->model.FindDevice("short"), nullptr);
  EXPECT_TRUE(s->model.degraded);
}

TEST(BadLines, SectionsAndRobotKeys) {
  auto p = Parse(
      "stray 1\n"                      // 1: before any section
      "[WHEELS]\nfoo 1 2 3\n"          // 2: unknown section, its line ignored
      "[ROBOT]\nvehicle hovercraft\n"  // 5: bad vehicle
      "colour red\n"                   // 6: unknown key
      "[IDENTIFIERS]\non 1\non 2\n"    // 9: twice
      "[PARAMETERS\n");                // 10: malformed tag, and no [END]
  std::vector<std::pair<DiagId, uint32_t>> got;
  for (size_t i = 0; i < p->diags.All().size(); ++i)
    got.push_back({p->diags.All()[i].id, p->Line(i)});
  std::vector<std::pair<DiagId, uint32_t>> want = {
      {DiagId::ModelBadLine, 1},     {DiagId::ModelUnknownSection, 2}, {DiagId::ModelRefused, 5},
      {DiagId::ModelBadLine, 6},     {DiagId::ModelDuplicateName, 9},  {DiagId::ModelBadLine, 10},
      {DiagId::ModelMissingEnd, 10}, {DiagId::ModelFileRejected, 1}};
  EXPECT_EQ(got, want) << p->Messages();
  EXPECT_TRUE(p->model.degraded);
  EXPECT_NE(p->diags.All()[0].message.find("stray 1"), std::string::npos);
  // Without the syntax errors (lines 1 and 10) the rest is read: an unknown
  // section and an unknown [ROBOT] key degrade the model (M-07), a bad
  // vehicle refuses it (its kinematics cannot be guessed).
  auto q = Parse(
      "[WHEELS]\nfoo 1 2 3\n[ROBOT]\nvehicle hovercraft\ncolour red\n"
      "[IDENTIFIERS]\non 1\non 2\n[END]\n");
  EXPECT_TRUE(q->model.refused) << q->Messages();
  EXPECT_TRUE(q->model.degraded) << q->Messages();
  EXPECT_EQ(q->model.reasons.size(), 2u) << q->Messages();
  EXPECT_EQ(q->model.FindIdentifier("on"), 2.0);
  auto v = Parse("[ROBOT]\nvehicel articulated\n[END]\n");
  EXPECT_TRUE(v->model.refused) << v->Messages();
}

TEST(BadLines, WarningsNameTheFileAndLine) {
  auto p = Parse("[PARAMETERS]\n\nmax_speed -1\n[END]\n", "robots/wp.ini");
  ASSERT_EQ(p->diags.All().size(), 1u);
  EXPECT_EQ(FormatText(p->sm, p->diags.All()[0]).rfind("robots/wp.ini:3:", 0), 0u) << p->Messages();
}

TEST(BadLines, TextAfterEndIsIgnored) {
  auto p = Parse("[PARAMETERS]\nmax_speed 0.5\n[END]\n\x01\x02 garbage\n");
  EXPECT_EQ(p->diags.All().size(), 0u) << p->Messages();
  EXPECT_DOUBLE_EQ(p->model.max_speed, 0.5);
}

// M-01: moro's sensors with the conservative envelope, flagged degraded.
TEST(Load, MissingFileFallsBackToTheConservativeDefaults) {
  auto p = Load("/nonexistent/dir/ROBO.INI");
  ASSERT_EQ(p->diags.All().size(), 1u);
  EXPECT_EQ(p->diags.All()[0].id, DiagId::ModelFileMissing);
  EXPECT_FALSE(p->diags.HasErrors());
  EXPECT_EQ(p->model.name, "defaults");
  EXPECT_EQ(p->model.source, "built-in (degraded)");
  EXPECT_TRUE(p->model.degraded);
  EXPECT_DOUBLE_EQ(p->model.max_speed, limits::kDegradedMaxSpeed);
  EXPECT_NE(p->model.FindDevice("scanner"), nullptr);
}

TEST(Load, UnknownBareNameIsAnError) {
  SourceManager sm;
  DiagnosticEngine diags;
  EXPECT_FALSE(LoadRobotModel("r2d2", sm, diags).has_value());
  ASSERT_EQ(diags.All().size(), 1u);
  EXPECT_EQ(diags.All()[0].id, DiagId::ModelUnknownRobot);
  EXPECT_NE(diags.All()[0].message.find("`moro`"), std::string::npos);
}

TEST(Load, ReadsAFileFromDisk) {
  auto p = Load(ILMR_SOURCE_DIR "/model/models/workpartner.ini");
  EXPECT_EQ(p->diags.All().size(), 0u) << p->Messages();
  EXPECT_EQ(p->model.name, "workpartner");
  EXPECT_EQ(p->model.Fingerprint(), Load("workpartner")->model.Fingerprint());
}

TEST(Fingerprint, IsStableAndDiffersBetweenModels) {
  auto moro = Load("moro"), wp = Load("workpartner"), dd = Load("diffdrive");
  EXPECT_EQ(moro->model.Fingerprint(), Load("moro")->model.Fingerprint());
  EXPECT_NE(moro->model.Fingerprint(), wp->model.Fingerprint());
  EXPECT_NE(moro->model.Fingerprint(), dd->model.Fingerprint());
  EXPECT_NE(wp->model.Fingerprint(), dd->model.Fingerprint());
  RobotModel changed = moro->model;
  changed.max_speed = 0.7;
  EXPECT_NE(changed.Fingerprint(), moro->model.Fingerprint());
  // Row order in the file does not matter.
  auto a = Parse("[OBJECTS]\ndoor 1\nbox 2\n[IDENTIFIERS]\na 1\nb 2\n[END]\n");
  auto b = Parse("[IDENTIFIERS]\nb 2\na 1\n[OBJECTS]\nbox 2\ndoor 1\n[END]\n");
  EXPECT_EQ(a->model.Fingerprint(), b->model.Fingerprint());
}

TEST(Fingerprint, CanonicalFormRoundTrips) {
  for (auto name : BundledRobotNames()) {
    auto p = Load(name);
    std::string text = FormatRobotModel(p->model);
    auto q = Parse(text);
    EXPECT_EQ(q->diags.All().size(), 0u) << name << "\n" << q->Messages();
    EXPECT_EQ(FormatRobotModel(q->model), text) << name;
    EXPECT_EQ(q->model.Fingerprint(), p->model.Fingerprint()) << name;
  }
}

TEST(Robustness, RandomBytesAndTruncationsNeverCrash) {
  std::mt19937 rng(42);
  std::string moro(*BundledRobotText("moro"));
  for (int i = 0; i < 300; ++i) {
    std::string text;
    if (i % 3 == 0) {
      text = moro.substr(0, rng() % moro.size());
    } else if (i % 3 == 1) {
      text.resize(rng() % 2000);
      for (char& c : text) c = static_cast<char>(rng());
    } else {
      text = moro;
      for (int k = 0; k < 20; ++k) text[rng() % text.size()] = static_cast<char>(rng());
    }
    auto p = Parse(text);
    EXPECT_LE(p->diags.All().size(), limits::kMaxModelWarnings + 2);
    EXPECT_GT(p->model.max_speed, 0);
    EXPECT_TRUE(std::isfinite(p->model.max_curvature));
    EXPECT_LE(p->model.default_speed, p->model.max_speed);
  }
}

// At the limit the file is read to its end (max_speed 0.5 is read), but
// each unknown key degrades it, so the speed is capped.
TEST(Robustness, AtTheWarningLimitNothingIsCut) {
  std::string text = "[PARAMETERS]\n";
  for (size_t i = 0; i < limits::kMaxModelWarnings; ++i) text += fmt::format("max_sped{} 1\n", i);
  auto p = Parse(text + "max_speed 0.5\n[END]\n");
  EXPECT_EQ(p->diags.All().size(), limits::kMaxModelWarnings);
  EXPECT_EQ(p->model.source, "ROBO.INI");
  EXPECT_EQ(p->model.reasons.size(), limits::kMaxModelWarnings);
  EXPECT_DOUBLE_EQ(p->model.max_speed, limits::kDegradedMaxSpeed);
  EXPECT_TRUE(p->model.degraded);
}

TEST(Robustness, OnePastTheWarningLimitTheRestIsIgnored) {
  std::string text = "[PARAMETERS]\n";
  for (size_t i = 0; i < limits::kMaxModelWarnings + 1; ++i)
    text += fmt::format("max_sped{} 1\n", i);
  auto p = Parse(text + "max_speed 0.5\n[END]\n");
  // kMaxModelWarnings warnings, ModelTooManyWarnings and ModelFileRejected
  // (the file is not used: M-08); the engine keeps limits::kMaxDiagnostics
  // of them and counts the rest.
  EXPECT_EQ(p->diags.WarningCount(), limits::kMaxModelWarnings + 2);
  if (limits::kMaxDiagnostics > limits::kMaxModelWarnings + 1) {
    EXPECT_EQ(p->diags.All().back().id, DiagId::ModelFileRejected);
  } else {
    EXPECT_EQ(p->diags.All().back().id, DiagId::CliMoreDiagnostics);
  }
  EXPECT_DOUBLE_EQ(p->model.max_speed, limits::kDegradedMaxSpeed);
  EXPECT_TRUE(p->model.degraded);
}

}  // namespace
}  // namespace ilmr
