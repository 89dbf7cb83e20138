// The command catalog as markdown: the command reference that
// docs/LANGUAGE.md holds (docs/gen's `commands` section, checked by a test)
// and ilmr-mcp serves as a resource. Rendered from grammar/command_catalog.cpp
// only, so the docs, the MCP resource and the checker cannot disagree.
#pragma once

#include <string>
#include <string_view>

namespace ilmr {

// The whole reference: a summary table, then each command by category.
std::string CommandReference();
// A markdown table cell: `|` escaped, never empty.
std::string MarkdownCell(std::string_view s);

}  // namespace ilmr
