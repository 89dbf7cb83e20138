// A stable, indented text dump of an Ast with the line:col where each node
// begins: what `ilmrc ast` prints and what golden tests compare.
#pragma once

#include <string>

#include "frontend/ast.h"
#include "grammar/source.h"

namespace ilmr {

// One node per line, two spaces of indent per depth:
//   main
//     block 1:1
//       command 1:1 turn (args 2)
//         arg 1:6 d=
//           number 1:8 90
std::string DumpAst(const SourceManager& sm, const Ast& ast);

}  // namespace ilmr
