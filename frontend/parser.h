// The ILMR recursive-descent parser: tokens to an Ast (frontend/ast.h). Each
// parse function implements one production of grammar/ilmr.ebnf and quotes it
// in the comment above it. The parser never stops at the first error: it
// gives one diagnostic for a broken line, skips to the end of that line (clox
// `synchronize`) and goes on, so it always returns a (partial) tree; lines it
// could not parse are StmtKind::Error nodes. It does not know the robot model
// and resolves no names: which command form or skill a call means is the
// checker's business.
#pragma once

#include <span>
#include <string_view>

#include "frontend/ast.h"
#include "grammar/diagnostics.h"
#include "grammar/source.h"

namespace ilmr {

// Lexes and parses `file`. Statements before the first skill header are
// Ast::main; every `Name:` or `Name(p, q):` header starts a SkillDef that runs
// to the next header or the end of the file.
Ast Parse(const SourceManager& sm, FileId file, DiagnosticEngine& diags);

// The fields a variable has and `v.field` may name, in reading order: the
// spellings of grammar/fields.def (kFieldNames).
std::span<const std::string_view> VariableFields();

}  // namespace ilmr
