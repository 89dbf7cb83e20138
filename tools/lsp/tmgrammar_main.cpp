// ilmr-tmgrammar: prints the TextMate grammar generated from the tables
// (textmate.h). Refresh the committed copy with
//   build/tools/lsp/ilmr-tmgrammar > tools/lsp/vscode/syntaxes/ilmr.tmLanguage.json
#include <cstdio>

#include "tools/lsp/textmate.h"

int main() {
  std::fputs(ilmr::lsp::TextMateGrammar().c_str(), stdout);
  return 0;
}
