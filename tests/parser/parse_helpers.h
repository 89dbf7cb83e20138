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

inline std::filesystem::path SourceDir() {
  return ILMR_SOURCE_DIR;
}

inline std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::vector<std::filesystem::path> FilesIn(const std::filesystem::path& dir,
                                                  std::string_view prefix = {}) {
  std::vector<std::filesystem::path> out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::string name = e.path().filename().string();
    if (e.path().extension() == ".ilmr" && name.rfind(prefix, 0) == 0) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

inline const Stmt& StmtAt(const Level& level, size_t block, size_t stmt) {
  return level.blocks.at(block).stmts.at(stmt);
}

}  // namespace ilmr::test
