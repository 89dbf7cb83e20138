// What each diagnostic of the registry (diagnostics.def) means and how to
// fix it: the long form behind `[Id]`, for `explain_diagnostic` in ilmr-mcp
// and any tool that explains an id. The table (diagnostic_help.def) is keyed
// by the registry's ids, so a row for an id that does not exist fails to
// compile; tests/mcp checks that every error an agent's task can meet (the
// Lex, Parse, Check and Run ids) has a row.
#pragma once

#include <optional>
#include <string_view>

#include "grammar/diagnostics.h"

namespace ilmr {

struct DiagnosticHelp {
  std::string_view meaning;  // what the rule is and why it exists
  std::string_view fix;      // what to change in the task (or the file)
};

// The row of `id`, or nullopt when the table has none.
std::optional<DiagnosticHelp> HelpFor(DiagId id);
// The phase an id belongs to, from its prefix: "lexer", "parser", "static
// checker", "robot model", "program image", "run time", "world",
// "ROS 2 robot bus", "command line".
std::string_view PhaseOf(DiagId id);

}  // namespace ilmr
