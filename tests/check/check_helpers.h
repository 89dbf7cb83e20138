// Shared helpers of the checker tests: parse and check a text or a file with
// a bundled robot model and (optionally) the stdlib skill library, and look
// at the diagnostics as "Id@line:col" strings.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "frontend/checker.h"
#include "frontend/parser.h"
#include "frontend/skills.h"
#include "model/robot_model.h"
#include "tests/common/source_files.h"

namespace ilmr::test {

// The robot a test file names in a leading `// robot: NAME` line, else moro.
inline std::string RobotOf(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line) && line.rfind("//", 0) == 0) {
    auto at = line.find("robot:");
    if (at == std::string::npos) continue;
    std::string name = line.substr(at + 6);
    name.erase(0, name.find_first_not_of(' '));
    name.erase(name.find_last_not_of(" \r") + 1);
    return name;
  }
  return "moro";
}

struct Checked {
  SourceManager sm;
  DiagnosticEngine parse_diags;  // parser and library loading
  DiagnosticEngine diags;        // the checker's
  RobotModel model;
  SkillTable skills;
  FileId file = kNoFile;
  Ast ast;
  CheckResult result;

  LineCol At(SourceRange r) const { return sm.Begin(r); }
  // "Id@line:col" for every checker diagnostic, in order.
  std::vector<std::string> Ids() const {
    std::vector<std::string> out;
    for (const auto& d : diags.All()) {
      LineCol lc = d.range.Valid() ? sm.Begin(d.range) : LineCol{};
      out.push_back(fmt::format("{}@{}:{}", Info(d.id).name, lc.line, lc.col));
    }
    return out;
  }
  // "Id@line" only.
  std::vector<std::string> IdLines() const {
    std::vector<std::string> out;
    for (const auto& d : diags.All()) {
      LineCol lc = d.range.Valid() ? sm.Begin(d.range) : LineCol{};
      out.push_back(fmt::format("{}@{}", Info(d.id).name, lc.line));
    }
    return out;
  }
  std::string Text() const {
    std::string out;
    for (const auto& d : diags.All()) out += FormatText(sm, d) + "\n";
    return out;
  }
  const Stmt& MainStmt(size_t block, size_t index) const {
    return ast.main.blocks.at(block).stmts.at(index);
  }
};

struct CheckOptions {
  std::string robot = "moro";
  bool stdlib = true;
};

inline std::unique_ptr<Checked> CheckText(std::string text, CheckOptions opt = {}) {
  auto c = std::make_unique<Checked>();
  auto model = LoadRobotModel(opt.robot, c->sm, c->parse_diags);
  if (model) c->model = *model;
  if (opt.stdlib)
    c->skills.LoadDir((SourceDir() / "stdlib_skills").string(), c->sm, c->parse_diags);
  c->file = c->sm.Add("task.ilmr", std::move(text));
  c->ast = Parse(c->sm, c->file, c->parse_diags);
  c->result = Check(c->ast, c->skills, c->model, c->sm, c->diags);
  return c;
}

// No parser (or library loading) error or warning; notes are fine.
inline bool ParseClean(const Checked& c) {
  return c.parse_diags.ErrorCount() == 0 && c.parse_diags.WarningCount() == 0;
}

inline std::vector<std::string> ParseIds(const Checked& c) {
  std::vector<std::string> out;
  for (const auto& d : c.parse_diags.All()) out.push_back(FormatText(c.sm, d));
  return out;
}

}  // namespace ilmr::test
