// The rows of the command catalog (see command_catalog.h). Each command's
// forms and parameters are defined just above its row; the rows are in the
// order of ILMR_COMMANDS, which a static_assert checks.
#include "grammar/command_catalog.h"

#include <array>
#include <cctype>
#include <string>

#include "grammar/ascii.h"

namespace ilmr {
namespace {

constexpr uint16_t kNum = kAcceptNumber;
constexpr uint16_t kVar = kAcceptVariable;
constexpr uint16_t kKw = kAcceptKeyword;
constexpr uint16_t kSens = kAcceptSensor;
constexpr uint16_t kObj = kAcceptObject;
constexpr uint16_t kIdent = kAcceptIdentifier;
constexpr uint16_t kName = kAcceptName;
constexpr uint16_t kText = kAcceptText;

// Shorthands for the rows: P = positional, K = keyed (`d=`), O = optional.
constexpr ParamSpec P(std::string_view name, uint16_t accept, std::string_view unit, RangeKind r,
                      std::string_view help, std::string_view choices = {}) {
  return {name, {}, accept, choices, unit, r, false, false, {}, help};
}
constexpr ParamSpec O(std::string_view name, uint16_t accept, std::string_view unit, RangeKind r,
                      std::string_view def, std::string_view help, std::string_view choices = {}) {
  return {name, {}, accept, choices, unit, r, true, false, def, help};
}
constexpr ParamSpec Flag(std::string_view word, std::string_view help) {
  return {word, {}, kKw, word, {}, RangeKind::None, true, false, "not given", help};
}
constexpr ParamSpec Kw(std::string_view name, std::string_view choices, std::string_view help) {
  return {name, {}, kKw, choices, {}, RangeKind::None, false, false, {}, help};
}
constexpr ParamSpec K(std::string_view key, std::string_view name, std::string_view unit,
                      RangeKind r, bool optional, std::string_view help) {
  return {name, key, kNum, {}, unit, r, optional, false, optional ? "unchanged" : "", help};
}
constexpr ParamSpec Rep(std::string_view name, uint16_t accept, std::string_view unit,
                        std::string_view help) {
  return {name, {}, accept, {}, unit, RangeKind::None, true, true, {}, help};
}

// ---- define ----------------------------------------------------------------
constexpr ParamSpec kMoveModeP[] = {
    P("mode", kIdent, "", RangeKind::None,
      "a movement mode of the robot model's [IDENTIFIERS], e.g. wheels, rolking, parking")};
constexpr FormSpec kMoveModeF[] = {{"movemode(mode)", kMoveModeP}};

constexpr ParamSpec kLocModeP[] = {
    Kw("mode", "automatic|scanner|gps|odo",
       "automatic: chosen by situation; scanner: laser map; gps: satellite; odo: odometry only")};
constexpr FormSpec kLocModeF[] = {{"locmode(mode)", kLocModeP}};

constexpr ParamSpec kSpeedP[] = {
    P("value", kNum, "m/s", RangeKind::Speed, "speed; negative drives in reverse"),
    Flag("w", "wait: takes effect when the running movement command ends")};
constexpr FormSpec kSpeedF[] = {{"speed(value[, w])", kSpeedP}};

constexpr ParamSpec kBodyPoseP[] = {
    K("r", "roll", "deg", RangeKind::BodyRoll, true, "roll angle of the body"),
    K("p", "pitch", "deg", RangeKind::BodyPitch, true, "pitch angle of the body"),
    K("rc", "clearance", "m", RangeKind::Clearance, true, "road clearance")};
constexpr FormSpec kBodyPoseF[] = {{"bodypose(r=roll, p=pitch, rc=clearance)", kBodyPoseP}};

constexpr ParamSpec kLocateSetP[] = {P("x", kNum, "m", RangeKind::None, "x coordinate"),
                                     P("y", kNum, "m", RangeKind::None, "y coordinate"),
                                     P("h", kNum, "deg", RangeKind::HeadingDeg, "heading")};
constexpr ParamSpec kLocateGetP[] = {
    Kw("field", "x|y|h", "which coordinate to read into the bound variable's value")};
constexpr FormSpec kLocateF[] = {{"locate(x, y, h)", kLocateSetP},
                                 {"v = locate(x|y|h)", kLocateGetP}};

constexpr ParamSpec kAdvanceStopP[] = {P("distance", kNum, "m", RangeKind::NonNegative,
                                         "how far short of its goal the next movement stops")};
constexpr FormSpec kAdvanceStopF[] = {{"advancestop(distance)", kAdvanceStopP}};

constexpr ParamSpec kObsAvoidP[] = {Kw(
    "mode", "on|off|stop", "on: avoid obstacles; off: ignore them; stop: stop in front of them")};
constexpr FormSpec kObsAvoidF[] = {{"obsavoid(on|off|stop)", kObsAvoidP}};

constexpr ParamSpec kRecordCloseP[] = {Kw("close", "close", "stop recording")};
constexpr ParamSpec kRecordP[] = {
    P("path", kName, "", RangeKind::None,
      "name of the path to record into; closed, it is kept as NAME.path in the run's paths "
      "folder for later runs")};
constexpr FormSpec kRecordF[] = {{"record(close)", kRecordCloseP}, {"record(path)", kRecordP}};

constexpr ParamSpec kUseP[] = {
    Kw("start", "abspos|goalpos",
       "abspos: plan from the measured pose; goalpos: from the previous goal pose")};
constexpr FormSpec kUseF[] = {{"use(abspos|goalpos)", kUseP}};

constexpr ParamSpec kSavePosP[] = {
    P("name", kName, "", RangeKind::None, "name of the stored position"),
    O("device", kSens, "", RangeKind::None, "the robot's pose",
      "pointing device whose hit point is stored, e.g. laser: where its beam straight ahead "
      "meets something")};
constexpr FormSpec kSavePosF[] = {{"savepos(name[, device])", kSavePosP}};

constexpr ParamSpec kCreatePathP[] = {P("name", kName, "", RangeKind::None, "name of the path"),
                                      Rep("x", kNum, "m", "x of a via point"),
                                      Rep("y", kNum, "m", "y of a via point")};
constexpr FormSpec kCreatePathF[] = {{"createpath(name, x1, y1, x2, y2, ...)", kCreatePathP}};

// ---- movement --------------------------------------------------------------
constexpr ParamSpec kGoaheadP[] = {
    O("distance", kNum, "m", RangeKind::None, "until broken", "distance; negative goes back")};
constexpr FormSpec kGoaheadF[] = {{"goahead([distance])", kGoaheadP}};

constexpr ParamSpec kTurnExactP[] = {
    K("d", "angle", "deg", RangeKind::None, false, "turning angle; positive turns left"),
    K("c", "curvature", "1/m", RangeKind::Curvature, false, "turning curvature, 1/radius")};
constexpr ParamSpec kTurnAbstractP[] = {
    Kw("side", "left|right", "turn when there is room; until then follow the wall on that side")};
constexpr ParamSpec kTurnVarP[] = {
    P("target", kVar, "", RangeKind::None, "turn to the pose stored in the variable")};
constexpr FormSpec kTurnF[] = {{"turn(d=angle, c=curvature)", kTurnExactP},
                               {"turn(left|right)", kTurnAbstractP},
                               {"turn(variable)", kTurnVarP}};

constexpr ParamSpec kFollowPathP[] = {
    P("path", kName | kVar, "", RangeKind::None,
      "a recorded or created path; `home`: the way back to where the run started"),
    Flag("reverse", "drive backwards (same as a negative speed)"),
    Flag("backwards", "follow the path from its end to its beginning")};
constexpr FormSpec kFollowPathF[] = {{"followpath(path[, reverse][, backwards])", kFollowPathP}};

constexpr ParamSpec kFollowWallP[] = {
    Kw("side", "left|right|middle", "which wall to follow; middle keeps between two walls"),
    O("distance", kNum, "m", RangeKind::Positive, "model followwall_d",
      "distance to keep from the wall")};
constexpr FormSpec kFollowWallF[] = {{"followwall(left|right|middle[, distance])", kFollowWallP}};

constexpr ParamSpec kFollowTargetP[] = {
    P("target", kObj | kVar, "", RangeKind::None, "an object of the robot model"),
    P("distance", kNum, "m", RangeKind::Positive, "distance to keep to the target")};
constexpr FormSpec kFollowTargetF[] = {{"followtarget(target, distance)", kFollowTargetP}};

constexpr ParamSpec kGotoXYP[] = {
    P("x", kNum, "m", RangeKind::None, "goal x"), P("y", kNum, "m", RangeKind::None, "goal y"),
    O("h", kNum, "deg", RangeKind::HeadingDeg, "heading of the straight line to the goal",
      "goal heading"),
    Flag("r",
         "may reverse when the direct path is too tight: the reverse-and-turn, or the "
         "shortest manoeuvre of arcs and straights")};
constexpr ParamSpec kGotoVarP[] = {
    P("target", kVar, "", RangeKind::None,
      "a variable holding a pose (a found door, a saved position)"),
    Flag("r",
         "may reverse when the direct path is too tight: the reverse-and-turn, or the "
         "shortest manoeuvre of arcs and straights")};
constexpr FormSpec kGotoXYF[] = {{"gotoxy(x, y[, h][, r])", kGotoXYP},
                                 {"gotoxy(variable[, r])", kGotoVarP}};
constexpr FormSpec kGotoRelXYF[] = {{"gotorelxy(x, y[, h][, r])", kGotoXYP},
                                    {"gotorelxy(variable[, r])", kGotoVarP}};

constexpr ParamSpec kApproachP[] = {P("target", kObj | kVar, "", RangeKind::None,
                                      "an object of the robot model or a variable holding a pose"),
                                    O("distance", kNum, "m", RangeKind::NonNegative,
                                      "model approach_d", "distance to stop from the target")};
constexpr FormSpec kApproachF[] = {{"approach(target[, distance])", kApproachP}};

// ---- action ----------------------------------------------------------------
constexpr ParamSpec kSensorP[] = {
    P("sensor", kSens, "", RangeKind::None, "name or number of a sensor of the robot model"),
    O("what", kKw | kObj | kNum | kVar, "", RangeKind::None, "all readings",
      "an object to look for (door), a side (left|right: the nearest echo on it) or a reading "
      "index",
      "left|right"),
    O("side", kKw, "", RangeKind::None, "both sides", "look only on this side", "left|right"),
    Flag("forever", "keep looking after a find; the variable holds the latest")};
constexpr FormSpec kSensorF[] = {{"sensor(sensor[, what][, side][, forever])", kSensorP}};

constexpr ParamSpec kFindTargetP[] = {
    P("sensor", kSens, "", RangeKind::None, "name or number of a sensor of the robot model"),
    P("object", kObj, "", RangeKind::None, "an object of the robot model")};
constexpr FormSpec kFindTargetF[] = {{"findtarget(sensor, object)", kFindTargetP}};

constexpr ParamSpec kActuatorP[] = {
    P("actuator", kSens, "", RangeKind::None, "name or number of an actuator of the robot model"),
    P("value", kKw | kNum, "", RangeKind::ActuatorValue,
      "on, off or a reference value within the actuator's range; `brake` on holds the robot "
      "still",
      "on|off")};
constexpr FormSpec kActuatorF[] = {{"actuator(actuator, value)", kActuatorP}};

constexpr ParamSpec kManipulateP[] = {
    Kw("task", "take|leave|getball|giveball", "the manipulation task to start")};
constexpr FormSpec kManipulateF[] = {{"manipulate(take|leave|getball|giveball)", kManipulateP}};

constexpr ParamSpec kInitP[] = {
    Rep("subsystem", kSens | kName | kVar, "",
        "a sensor or service to wait for, or a task variable to reset (as clear(v)); none "
        "means all sensors and services")};
constexpr FormSpec kInitF[] = {{"init([subsystem, ...])", kInitP}};

// ---- control flow ------------------------------------------------------------
constexpr FormSpec kIfF[] = {{"if(condition) … endif", {}}};
constexpr FormSpec kWhileF[] = {{"[v =] while(condition) … endwhile", {}}};
constexpr ParamSpec kBreakP[] = {
    O("what", kText, "", RangeKind::None, "everything (protective stop)",
      "a command name, a bound variable, or text of a command's source")};
constexpr FormSpec kBreakF[] = {{"break[(what)]", kBreakP}};
constexpr FormSpec kNoArgsF[] = {{"", {}}};
constexpr ParamSpec kWaitTimeP[] = {
    P("seconds", kNum, "s", RangeKind::NonNegative, "time to wait")};
constexpr ParamSpec kWaitVarP[] = {
    P("variable", kVar, "", RangeKind::None, "wait until its status is 1")};
constexpr FormSpec kWaitF[] = {{"wait(seconds)", kWaitTimeP}, {"wait(variable)", kWaitVarP}};
constexpr FormSpec kCheckF[] = {{"check … checkend", {}}};
constexpr FormSpec kCheckendF[] = {{"checkend", {}}};
constexpr ParamSpec kClearP[] = {P("variable", kVar, "", RangeKind::None, "the variable to reset")};
constexpr FormSpec kClearF[] = {{"clear(variable)", kClearP}};

using C = CommandCategory;
constexpr std::string_view kMoveWrites = "status, ok, dist, value, x, y, h (final pose)";

// id, name, category, movement, statement, blocks_cursor, parens_optional, forms, writes, help,
// example
constexpr CommandSpec kCatalog[] = {
    {CommandId::MoveMode, "movemode", C::Define, false, false, false, false, kMoveModeF,
     "status, ok", "select the robot's locomotion mode (through the HAL)", "movemode(wheels)"},
    {CommandId::LocMode, "locmode", C::Define, false, false, false, false, kLocModeF, "status, ok",
     "select the navigation mode", "locmode(odo)"},
    {CommandId::Speed, "speed", C::Define, false, false, false, false, kSpeedF, "status, ok, value",
     "set the speed of the current (or, with w, the next) movement", "speed(-0.5), speed(0.6,w)"},
    {CommandId::BodyPose, "bodypose", C::Define, false, false, false, false, kBodyPoseF,
     "status, ok", "set the body's roll, pitch and road clearance at once",
     "bodypose(r=10,p=20,rc=0.5)"},
    {CommandId::Locate, "locate", C::Define, false, false, false, false, kLocateF,
     "status, ok, value, x, y, h", "set the pose of dead reckoning, or read one coordinate",
     "locate(2.5,7.8,180), x=locate(x)"},
    {CommandId::AdvanceStop, "advancestop", C::Define, false, false, false, false, kAdvanceStopF,
     "status, ok", "make the next movement command stop short of its goal", "advancestop(1.0)"},
    {CommandId::ObsAvoid, "obsavoid", C::Define, false, false, false, false, kObsAvoidF,
     "status, ok", "switch the obstacle-avoidance behaviour", "obsavoid(on)"},
    {CommandId::Record, "record", C::Define, false, false, false, false, kRecordF,
     "status, ok, dist",
     "record the driven path under a name, or close the recording (and keep the path for "
     "later runs)",
     "record(path_1), record(close)"},
    {CommandId::Use, "use", C::Define, false, false, false, false, kUseF, "status, ok",
     "plan the next movement from the measured pose or the previous goal", "use(goalpos)"},
    {CommandId::SavePos, "savepos", C::Define, false, false, false, false, kSavePosF,
     "status, ok, x, y, h", "store the current pose (or a pointed position) under a name",
     "savepos(pos1), savepos(pos2,laser)"},
    {CommandId::CreatePath, "createpath", C::Define, false, false, false, false, kCreatePathF,
     "status, ok, dist", "create a named path through the given points",
     "createpath(path1,0.0,0.0,5.0,1.0,6.0,5.0)"},

    {CommandId::Goahead, "goahead", C::Movement, true, false, false, false, kGoaheadF, kMoveWrites,
     "drive straight ahead (or back) a distance", "goahead(-1.45), goahead(dist1)"},
    {CommandId::Turn, "turn", C::Movement, true, false, false, false, kTurnF, kMoveWrites,
     "turn along an arc: exact angle and curvature, to a side, or to a stored pose",
     "turn(d=90,c=0.2), turn(left), turn(todoor)"},
    {CommandId::FollowPath, "followpath", C::Movement, true, false, false, false, kFollowPathF,
     kMoveWrites, "follow a recorded or created path, or the way the robot came back home",
     "followpath(path_1), followpath(path2,reverse,backwards), followpath(home)"},
    {CommandId::FollowWall, "followwall", C::Movement, true, false, false, false, kFollowWallF,
     kMoveWrites, "drive along a wall at a distance, or in the middle of a corridor",
     "followwall(middle), followwall(left,2.5)"},
    {CommandId::FollowTarget, "followtarget", C::Movement, true, false, false, false,
     kFollowTargetF, kMoveWrites, "follow a moving target at a distance", "followtarget(user,5)"},
    {CommandId::GotoXY, "gotoxy", C::Movement, true, false, false, false, kGotoXYF, kMoveWrites,
     "drive to a position in world coordinates",
     "gotoxy(3,4,180), gotoxy(myDoor), gotoxy(myDoor,r)"},
    {CommandId::GotoRelXY, "gotorelxy", C::Movement, true, false, false, false, kGotoRelXYF,
     kMoveWrites, "drive to a position relative to the robot", "gotorelxy(3,4,180)"},
    {CommandId::Approach, "approach", C::Movement, true, false, false, false, kApproachF,
     kMoveWrites, "drive towards a target and stop at a distance from it", "approach(box,0.5)"},

    {CommandId::Sensor, "sensor", C::Action, false, false, false, false, kSensorF,
     "status, ok, value, x, y, h", "read a sensor, or look for an object with it",
     "door=sensor(scanner,door,left)"},
    {CommandId::FindTarget, "findtarget", C::Action, false, false, false, false, kFindTargetF,
     "status, ok, x, y, h", "locate an object with a camera or scanner",
     "door=findtarget(scanner,door)"},
    {CommandId::Actuator, "actuator", C::Action, false, false, false, false, kActuatorF,
     "status, ok, value", "set an actuator directly", "actuator(brake,on), actuator(leg1,90)"},
    {CommandId::Manipulate, "manipulate", C::Action, false, false, false, false, kManipulateF,
     "status, ok", "start a manipulation task and wait for its acknowledgement",
     "manipulate(take)"},
    {CommandId::Init, "init", C::Action, false, false, true, true, kInitF, "status, ok",
     "initialise sensors and services; the block waits until done", "init(), init(navi)"},

    {CommandId::If, "if", C::Control, false, true, false, false, kIfF, "",
     "when the condition first becomes true, run the body once",
     "if(door) break(followwall) endif"},
    {CommandId::While, "while", C::Control, false, true, false, false, kWhileF, "status, ok",
     "run the body again and again while the condition holds", "loop=while(cnt<5) … endwhile"},
    {CommandId::Break, "break", C::Control, false, false, false, true, kBreakF, "",
     "end everything (protective stop) or the commands that match",
     "break, break(followwall), break(turn(d=)", /*vm_handled=*/true, /*ends_at_once=*/true},
    {CommandId::Stop, "stop", C::Control, false, false, false, true, kNoArgsF, "",
     "pause the robot: suspend the running movement (controlled standstill) and hold actuator and "
     "manipulate requests; cursors, timers, guards and sensors go on",
     "stop", /*vm_handled=*/true, /*ends_at_once=*/true},
    {CommandId::Cont, "cont", C::Control, false, false, false, true, kNoArgsF, "",
     "resume the suspended movement from where the robot stands, and the held requests", "cont",
     /*vm_handled=*/true, /*ends_at_once=*/true},
    {CommandId::Wait, "wait", C::Control, false, false, true, false, kWaitF, "",
     "hold this block's cursor for a time or until a variable's status is 1",
     "wait(4.5), wait(door)", /*vm_handled=*/true},
    {CommandId::Check, "check", C::Control, false, true, false, true, kCheckF, "",
     "lines until checkend are checked but never run", "check goahead(3) checkend"},
    {CommandId::Checkend, "checkend", C::Control, false, true, false, true, kCheckendF, "",
     "close a check region", "checkend"},
    {CommandId::Clear, "clear", C::Control, false, false, false, false, kClearF, "",
     "reset every field of a variable", "clear(counter)", /*vm_handled=*/true,
     /*ends_at_once=*/true},
};

constexpr bool RowsInOrder() {
  for (size_t i = 0; i < std::size(kCatalog); ++i) {
    if (static_cast<size_t>(kCatalog[i].id) != i) return false;
  }
  return std::size(kCatalog) == static_cast<size_t>(CommandId::kCount);
}
static_assert(RowsInOrder(), "kCatalog rows must follow ILMR_COMMANDS order");

}  // namespace

std::string_view CategoryName(CommandCategory c) {
  return NameIn(kCategoryNames, c);
}

std::string_view CategoryTitle(CommandCategory c) {
#define ILMR_TITLE(e, name, title) std::string_view{title},
  static constexpr std::string_view kTitles[] = {ILMR_COMMAND_CATEGORIES(ILMR_TITLE)};
#undef ILMR_TITLE
  return NameIn(kTitles, c);
}

std::span<const CommandSpec> Catalog() {
  return kCatalog;
}
const CommandSpec& Spec(CommandId id) {
  return kCatalog[static_cast<size_t>(id)];
}

std::optional<CommandId> FindCommand(std::string_view name) {
  for (const auto& c : kCatalog) {
    if (EqualsIgnoreCase(c.name, name)) return c.id;
  }
  return std::nullopt;
}

bool IsChoice(const ParamSpec& p, std::string_view word) {
  std::string_view rest = p.choices;
  while (!rest.empty()) {
    size_t bar = rest.find('|');
    if (EqualsIgnoreCase(rest.substr(0, bar), word)) return true;
    if (bar == std::string_view::npos) break;
    rest.remove_prefix(bar + 1);
  }
  return false;
}

std::string AcceptText(const ParamSpec& p) {
  std::string out;
  auto add = [&](std::string_view s) {
    if (!out.empty()) out += " or ";
    out += s;
  };
  if (p.accept & kAcceptKeyword) {
    std::string kws;
    std::string_view rest = p.choices;
    kws = "`" + std::string(rest) + "`";
    for (auto& ch : kws) {
      if (ch == '|') ch = '/';
    }
    add(kws);
  }
  if (p.accept & kAcceptNumber)
    add(p.unit.empty() ? "a number" : "a number in " + std::string(p.unit));
  if (p.accept & kAcceptVariable) add("a variable");
  if (p.accept & kAcceptSensor) add("a sensor of the robot model");
  if (p.accept & kAcceptObject) add("an object of the robot model");
  if (p.accept & kAcceptIdentifier) add("an identifier of the robot model");
  if (p.accept & kAcceptName) add("a name");
  if (p.accept & kAcceptText) add("text");
  return out;
}

std::string_view ReadName(const ParamSpec& p) {
  return p.key.empty() ? p.name : p.key;
}

std::optional<uint8_t> FindParam(const FormSpec& form, std::string_view name) {
  for (size_t i = 0; i < form.params.size(); ++i) {
    if (ReadName(form.params[i]) == name) return static_cast<uint8_t>(i);
  }
  return std::nullopt;
}

bool AnyFormHas(const CommandSpec& spec, std::string_view name) {
  for (const FormSpec& f : spec.forms) {
    if (FindParam(f, name)) return true;
  }
  return false;
}

}  // namespace ilmr
