// The static checker: resolves every name of a parsed task (commands against
// the catalog, skills against the skill table, sensors, objects and
// identifiers against the robot model), matches arguments to a command form,
// checks literal values against the robot's limits, and runs the whole-task
// checks (variables read but never assigned, waits that can never end,
// breaks that match nothing, recursive skills, record(close) without a
// record, priority not first). It never stops at the first error and never
// throws on a broken tree; each finding is a diagnostic from
// grammar/diagnostics.def pointing at the offending name or argument.
//
// WHAT THE LOWERING MAY RELY ON after Check() gave no error (diags.HasErrors()
// false), for the task's main level and every body of every skill in the
// table it can run (see "Skills" below):
//
// Statements
//  - Every StmtKind::Command has target Command or Skill, never Unresolved.
//    Command: `command` is the catalog id (never a `statement` row such as
//    If/While/Check) and `form` a valid index into Spec(command).forms.
//    Skill: `skill` is a valid index into the SkillTable and args.size()
//    equals that skill's params.size().
//  - An Assign whose value is a lone Name that names a skill is a skill call:
//    assign_is_skill_call true, target Skill, `skill` set, `binding` the
//    variable (`Over = Takebox`). Every other Assign has target Unresolved and
//    assign_is_skill_call false: `binding = expr`. A skill name always wins
//    over a variable of the same name.
//  - Priority statements are the first statement of their block.
//  - Recursion: no skill reaches itself through calls, so inlining or calling
//    skills terminates (depth ≤ number of skills).
//
// Arguments of a Command statement with target Command (form F):
//  - role is never Unresolved. param is an index into F.params; arguments
//    with a `key` have the param of that key. For repeat groups (createpath's
//    x, y; init's subsystems) param cycles through the group in order and
//    the count is a whole number of groups. Every non-optional, non-repeat
//    param of F has exactly one argument. Arguments appear in source order;
//    positional ones are in increasing param order (optional ones may be
//    skipped).
//  - Number: `value` is the numeric expression; is_const/const_value hold its
//    folded value when it is constant (literals, unary minus, arithmetic,
//    model constants). A constant value respects the param's RangeKind.
//  - Variable: `word` is the variable name (value is its Name expr).
//  - Keyword: `word` is one of the param's choices, lowercase.
//  - Sensor: device_id is the model device's id; `word` its name (also when
//    the source gave the integer id).
//  - Object: `word` is a model object name.
//  - Identifier: `word` is a model identifier; const_value its value,
//    is_const true.
//  - Name: `word` is the free name (path, saved position, init subsystem).
//  - Text: `text` is the raw break text (value null). A bare `break` is form
//    0 with no arguments.
// Arguments of a skill call: role Variable (a bare variable name, `word`
// set) or Number (any other expression, folded as above); param is the index
// of the skill parameter it binds (positional order, or by `key` = param
// name).
//
// Skills: the sema guarantees hold for the bodies of CheckResult::skills_used
// and task_skills (the skills this task can run); other library skills are
// left as they were.
//
// Names
//  - CheckResult::variables lists every global variable of the task (bound,
//    assigned or saved with savepos), in order of first appearance: the
//    task's main level, then its own skills, then the library skills it
//    reaches (table order). Variable arguments and Field expressions always
//    name a variable. A Name expression (in a Number argument, a condition
//    or an assignment) whose name is not in `variables` is a model constant
//    listed in CheckResult::constants. Inside a skill body, a name equal to
//    one of that skill's params is the parameter (a local of the call),
//    before either rule.
//  - `savepos(name)` defines `name` as a variable holding the saved pose.
//  - Lines inside `check … checkend` are checked like the rest; the lowering
//    skips them (it must still not run them).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "frontend/ast.h"
#include "frontend/skills.h"
#include "grammar/diagnostics.h"
#include "grammar/source.h"
#include "model/robot_model.h"

namespace ilmr {

struct CheckResult {
  // Global variables, in order of first appearance (see above).
  std::vector<std::string> variables;
  // Names read in expressions that are model identifiers or parameters
  // (`lowbattery`), with their values.
  std::map<std::string, double> constants;
  // Skill-table indices reachable from the task's main level, callees before
  // their callers (so each can be compiled after the skills it calls).
  std::vector<int> skills_used;
  // Skill-table indices of the skills defined in the task file itself.
  std::vector<int> task_skills;
};

// Adds task.skills to `skills`, then checks the task's main level, the
// task's own skills and every library skill they reach (each body once, as
// one unit: they share the task's variables), filling the sema fields of
// ast.h. Library skills the task does not reach are not checked (they may
// use devices this robot lacks); CheckLibrary checks those.
// A table serves one task: check another task with a fresh copy of the
// library table, or its skills clash with this task's (CheckDuplicateSkill).
CheckResult Check(Ast& task, SkillTable& skills, const RobotModel& model, const SourceManager& sm,
                  DiagnosticEngine& diags);

// Checks every skill of the table as one unit (no task): for `ilmrc check`
// of a skill folder and the stdlib's own test.
void CheckLibrary(SkillTable& skills, const RobotModel& model, const SourceManager& sm,
                  DiagnosticEngine& diags);

// Looks a name up among the model's identifiers and parameters (also without
// underscores: `lowbattery` finds `low_battery`); the typed battery limit
// answers `lowbattery` when the file does not name it.
std::optional<double> ModelConstant(const RobotModel& model, std::string_view name);

}  // namespace ilmr
