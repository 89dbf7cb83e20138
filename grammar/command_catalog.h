// The command catalog: every elementary command of ILMR exactly once (seed
// Table 7, 33 commands in four categories). The parser, the static checker,
// the lowering, the VM's command registry, docs/LANGUAGE.md, `--help` texts
// and the language server all read this table; there is no second list.
//
// A command has one or more *forms* (turn has `d=…,c=…`, `left|right` and a
// variable); a form is a list of parameters. A parameter says what an
// argument may be (a set of ArgAccept bits), its unit and the robot-model
// range it must respect, whether it is optional, and one line of help.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "grammar/enum_names.h"

namespace ilmr {

// The ids, in catalog order. command_catalog.cpp holds the rows and
// static_asserts that row i has id i.
// clang-format off
#define ILMR_COMMANDS(X)                                                                   \
  X(MoveMode) X(LocMode) X(Speed) X(BodyPose) X(Locate) X(AdvanceStop) X(ObsAvoid)         \
  X(Record) X(Use) X(SavePos) X(CreatePath)                                                \
  X(Goahead) X(Turn) X(FollowPath) X(FollowWall) X(FollowTarget) X(GotoXY) X(GotoRelXY)    \
  X(Approach)                                                                              \
  X(Sensor) X(FindTarget) X(Actuator) X(Manipulate) X(Init)                                \
  X(If) X(While) X(Break) X(Stop) X(Cont) X(Wait) X(Check) X(Checkend) X(Clear)
// clang-format on

enum class CommandId : uint16_t {
#define ILMR_X(id) id,
  ILMR_COMMANDS(ILMR_X)
#undef ILMR_X
      kCount
};

// X(Enumerator, name, title in the docs)
// clang-format off
#define ILMR_COMMAND_CATEGORIES(X)                 \
  X(Define, "define", "Define commands")         \
  X(Movement, "movement", "Movement commands")   \
  X(Action, "action", "Action commands")         \
  X(Control, "control", "Control-flow commands")
// clang-format on
enum class CommandCategory : uint8_t { ILMR_COMMAND_CATEGORIES(ILMR_ENUMERATOR) };
inline constexpr std::string_view kCategoryNames[] = {ILMR_COMMAND_CATEGORIES(ILMR_ENUM_NAME)};
std::string_view CategoryName(CommandCategory c);
// The heading of the category's section in docs/COMMANDS.md.
std::string_view CategoryTitle(CommandCategory c);

// What an argument may be. A parameter accepts a union of these.
enum ArgAccept : uint16_t {
  kAcceptNumber = 1 << 0,      // a numeric expression: literal, variable's value, arithmetic
  kAcceptVariable = 1 << 1,    // a variable as a whole (a pose, a found door)
  kAcceptKeyword = 1 << 2,     // one of the parameter's `choices`
  kAcceptSensor = 1 << 3,      // a sensor/actuator name of the robot model, or its integer id
  kAcceptObject = 1 << 4,      // an object name of the robot model ([OBJECTS])
  kAcceptIdentifier = 1 << 5,  // an identifier of the robot model ([IDENTIFIERS])
  kAcceptName = 1 << 6,        // a free name: a file, path or saved position (not a read)
  kAcceptText = 1 << 7,        // raw source text up to the closing parenthesis (break)
};

// Which robot-model limit a numeric parameter must respect.
enum class RangeKind : uint8_t {
  None,
  Speed,          // −max_speed … +max_speed
  Curvature,      // −max_curvature … +max_curvature
  HeadingDeg,     // −180 … 180
  BodyRoll,       // model body_roll_min … body_roll_max (degrees)
  BodyPitch,      // model body_pitch_min … body_pitch_max (degrees)
  Clearance,      // model clearance_min … clearance_max (metres)
  ActuatorValue,  // the named actuator's min … max
  Positive,       // > 0
  NonNegative,    // >= 0
};

struct ParamSpec {
  std::string_view name;     // what the docs call it: "distance"
  std::string_view key;      // "d" for a named argument `d=…`; empty when positional
  uint16_t accept;           // ArgAccept bits
  std::string_view choices;  // keywords, `|`-separated: "left|right|middle"
  std::string_view unit;     // "m", "m/s", "deg", "1/m", "s" or empty
  RangeKind range;
  bool optional;
  bool repeat;                // the trailing parameters with repeat form a group given 0+ times
  std::string_view default_;  // what an omitted optional parameter means
  std::string_view help;
};

struct FormSpec {
  std::string_view syntax;  // "turn(d=angle, c=curvature)"
  std::span<const ParamSpec> params;
};

struct CommandSpec {
  CommandId id;
  std::string_view name;  // lowercase; the language is case-insensitive
  CommandCategory category;
  bool movement;         // takes the movement lock (one runs at a time, FIFO)
  bool statement;        // structural syntax the parser handles itself (if, while, check…)
  bool blocks_cursor;    // stops its block's cursor until it ends (wait, init)
  bool parens_optional;  // may be written bare: `stop`, `break`, `init`
  std::span<const FormSpec> forms;
  std::string_view writes;  // variable fields it writes when bound
  std::string_view help;
  std::string_view example;
  // Run by the VM itself (the lowering emits its opcode; no call site and no
  // runtime factory): wait, break, stop, cont, clear.
  bool vm_handled = false;
  // Done the moment it runs, so binding it to a variable is refused
  // (CheckNotBindable): break, stop, cont, clear.
  bool ends_at_once = false;
};

std::span<const CommandSpec> Catalog();
const CommandSpec& Spec(CommandId id);
// Case-insensitive lookup by name.
std::optional<CommandId> FindCommand(std::string_view name);
// True when `word` is one of a parameter's `|`-separated choices (case-insensitive).
bool IsChoice(const ParamSpec& p, std::string_view word);
// Human text for what a parameter accepts: "a number in m/s or a variable".
std::string AcceptText(const ParamSpec& p);

// What a command calls a parameter when it reads its argument
// (CommandContext::Arg): its key when it has one (`d`, `c`, `rc`), else its
// name (`distance`, `target`, `forever`). Unique within a form (a test checks).
std::string_view ReadName(const ParamSpec& p);
// The index of the parameter called `name` in `form`, or nullopt.
std::optional<uint8_t> FindParam(const FormSpec& form, std::string_view name);
// Whether some form of `spec` has a parameter called `name`.
bool AnyFormHas(const CommandSpec& spec, std::string_view name);

}  // namespace ilmr
