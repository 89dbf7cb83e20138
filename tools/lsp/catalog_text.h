// The language server's texts from the one command catalog and the robot
// model: a command's hover (help, forms, parameters with units and the active
// robot's ranges), completion snippets of its forms, the parameter words and
// the reserved words. Nothing here is spelled twice: the words come from
// grammar/command_catalog.cpp and frontend/tokens.def, so the TextMate
// grammar's keyword lists are checked against the same functions.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "grammar/command_catalog.h"
#include "model/robot_model.h"

namespace ilmr::lsp {

// The active robot's range for a numeric parameter ("−0.8…0.8 m/s on moro"),
// or empty when the parameter has none.
std::string RangeText(const ParamSpec& p, const RobotModel& model);
// Markdown hover of a command.
std::string CommandHover(const CommandSpec& spec, const RobotModel* model);
// Markdown hover of one parameter of a command form.
std::string ParamHover(const CommandSpec& spec, const FormSpec& form, const ParamSpec& p,
                       const RobotModel* model);
// A snippet (LSP snippet syntax) of a form: `turn(d=${1:angle}, c=${2:curvature})`;
// optional parameters are left out, keyword choices become `${1|left,right|}`.
std::string FormSnippet(const CommandSpec& spec, const FormSpec& form);
// The label of a form for signatures: its syntax without a `v = ` prefix.
std::string FormLabel(const CommandSpec& spec, const FormSpec& form);
// The reserved words of frontend/tokens.def plus `highest`, lowercase.
std::vector<std::string> ReservedWords();
// Every parameter word of the catalog (`left`, `forever`, `on`…), sorted, unique.
std::vector<std::string> ParameterWords();
// The names of the catalog's commands that are not statements, sorted.
std::vector<std::string> CommandNames();

}  // namespace ilmr::lsp
