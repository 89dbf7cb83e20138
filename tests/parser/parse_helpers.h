// Shared helpers of the parser tests: parse a string or a file, read files
// of the source tree, and look at diagnostics by id and line.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "frontend/ast.h"
#include "frontend/lexer.h"
#include "frontend/parser.h"
#include "grammar/diagnostics.h"
#include "grammar/source.h"
#include "tests/common/source_files.h"

namespace ilmr::test {

struct Parsed {
  SourceManager sm;
  DiagnosticEngine diags;
  FileId file = kNoFile;
  Ast ast;

  LineCol At(SourceRange r) const { return sm.Begin(r); }
  // "Id@line" for every diagnostic, in order: readable in failure messages.
  std::vector<std::string> Ids(bool with_notes = true) const {
    std::vector<std::string> out;
    for (const auto& d : diags.All()) {
      if (!with_notes && d.severity == Severity::Note) continue;
      out.push_back(std::string(Info(d.id).name) + "@" + std::to_string(sm.Begin(d.range).line));
    }
    return out;
  }
};

inline std::unique_ptr<Parsed> ParseText(std::string text, std::string name = "test.ilmr") {
  auto p = std::make_unique<Parsed>();
  p->file = p->sm.Add(std::move(name), std::move(text));
  p->ast = Parse(p->sm, p->file, p->diags);
  return p;
}

inline const Stmt& StmtAt(const Level& level, size_t block, size_t stmt) {
  return level.blocks.at(block).stmts.at(stmt);
}

}  // namespace ilmr::test
