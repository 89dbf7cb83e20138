// The TextMate grammar of ILMR (tools/lsp/vscode/syntaxes/ilmr.tmLanguage.json)
// generated from the tables: command names by category from the command
// catalog, reserved words from frontend/tokens.def, parameter words from the
// catalog's choices, fields from the parser. `ilmr-tmgrammar` prints it and
// tests/lsp checks that the committed file is what it prints.
#pragma once

#include <string>

namespace ilmr::lsp {

// The grammar as pretty-printed JSON (2-space indent, trailing newline).
std::string TextMateGrammar();

}  // namespace ilmr::lsp
