// LiveSession (live_session.h): lines of text to a growing, running program.
#include "tools/live/live_session.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

#include "bytecode/lower.h"
#include "frontend/ast.h"
#include "grammar/ascii.h"

namespace ilmr {
namespace {

bool IsUnclosed(DiagId id) {
  return id == DiagId::ParseExpectedEndif || id == DiagId::ParseExpectedEndwhile ||
         id == DiagId::ParseExpectedCheckend;
}

bool Blank(std::string_view line) {
  return std::all_of(line.begin(), line.end(),
                     [](char c) { return c == ' ' || c == '\t' || c == '\r'; });
}

}  // namespace

LiveSession::LiveSession(const CommandRegistry& registry, RobotModel model, SkillTable skills,
                         VmConfig config)
    : LiveSession(registry, TaskSetup{std::move(model), std::move(skills)}, config) {}

LiveSession::LiveSession(const CommandRegistry& registry, TaskSetup setup, VmConfig config)
    : setup_(std::move(setup)) {
  config.live = true;
  owned_ = std::make_unique<Vm>(registry, config);
  Start(*owned_);
}

LiveSession::LiveSession(Vm& vm, TaskSetup setup) : setup_(std::move(setup)) {
  Start(vm);
}

void LiveSession::Start(Vm& vm) {
  vm_ = &vm;
  CheckedSource empty;
  auto start = LowerVerified(empty, setup_, sm_);
  program_ = std::move(start.value());
  vm_->Load(program_);
}

LiveSession::~LiveSession() = default;

LineResult LiveSession::Reject(std::vector<Diagnostic> diags, std::string message) {
  vm_->EmitInput(false, message, {});
  LineResult r;
  r.status = LineStatus::Rejected;
  r.diagnostics = std::move(diags);
  r.message = std::move(message);
  return r;
}

LineResult LiveSession::Feed(std::string_view line) {
  if (!vm_->AcceptsInput()) {
    DiagnosticEngine d;
    d.Emit(DiagId::RunInputRefused, SourceRange{}, "a `priority = highest` block is running");
    pending_.clear();
    return Reject(d.All(), "input refused: a priority block is running");
  }
  if (pending_.empty() && Blank(line)) {
    new_block_ = true;
    LineResult r;
    r.message = "new block";
    return r;
  }
  pending_ += line;
  pending_ += '\n';
  return Accept(pending_, false);
}

LineResult LiveSession::FeedTask(std::string_view text) {
  pending_.clear();
  if (!vm_->AcceptsInput()) return Feed(text);  // the refusal
  std::string whole(text);
  if (whole.empty() || whole.back() != '\n') whole += '\n';
  new_block_ = true;
  return Accept(std::move(whole), true);
}

bool LiveSession::IsImmediateControl(const Ast& fragment) {
  if (fragment.main.blocks.size() != 1 || fragment.main.blocks[0].stmts.size() != 1) return false;
  const Stmt& s = fragment.main.blocks[0].stmts[0];
  if (s.kind != StmtKind::Command || s.target != CallTarget::Command) return false;
  switch (s.command) {
    case CommandId::Stop:
      vm_->OutsideStop();
      return true;
    case CommandId::Cont:
      vm_->OutsideCont();
      return true;
    case CommandId::Break:
      vm_->OutsideBreak(s.args.empty() ? std::string() : AsciiLower(s.args[0].text));
      return true;
    default:
      return false;
  }
}

LineResult LiveSession::Accept(std::string text, bool whole_task) {
  // One file name for every fragment: LowerAppend indexes Program::files by
  // name on each call, so a name per line would make each append slower
  // than the last. Positions are fragment-local; the input event says which.
  ++fragments_;
  FileId file = sm_.Add("<live>", text);
  DiagnosticEngine diags;
  CompileOptions options;  // syntax errors stop before the check
  CheckedSource fragment = ParseAndCheck(file, setup_, options, sm_, diags);
  if (fragment.syntax_errors) {
    bool other = false;
    for (const Diagnostic& d : diags.All())
      if (d.severity == Severity::Error && !IsUnclosed(d.id)) other = true;
    if (!other && !whole_task) {
      LineResult r;
      r.file = file;
      r.status = LineStatus::Pending;
      r.message = "more lines needed to close the block";
      for (const Diagnostic& d : diags.All())
        if (IsUnclosed(d.id)) r.message = d.message;  // the innermost open block
      return r;
    }
    pending_.clear();
    return Reject(diags.All(), "line rejected: syntax error");
  }
  pending_.clear();
  // Findings about the whole task are judged against the running program:
  // a variable assigned by an earlier line is known; a break that matches
  // nothing yet may match what comes later.
  std::vector<Diagnostic> errors;
  std::vector<Diagnostic> warnings;
  for (const Diagnostic& d : diags.All()) {
    bool known = false;
    if (d.id == DiagId::CheckVariableNeverAssigned || d.id == DiagId::CheckWaitNeverBound) {
      std::string name = AsciiLower(sm_.Text(d.range));
      known = std::find(program_.variables.begin(), program_.variables.end(), name) !=
              program_.variables.end();
    }
    if (d.id == DiagId::CheckBreakMatchesNothing) known = true;
    if (known) continue;
    (d.severity == Severity::Error ? errors : warnings).push_back(d);
  }
  if (!errors.empty()) return Reject(std::move(errors), "line rejected: check error");
  LineResult r;
  r.file = file;
  r.diagnostics = std::move(warnings);
  if (!whole_task && IsImmediateControl(fragment.ast)) {
    r.message = "done";
    return r;
  }
  AppendMode mode = new_block_ ? AppendMode::NewBlock : AppendMode::JoinCurrent;
  new_block_ = false;
  AppendResult ar = LowerAppend(program_, fragment.ast, setup_.skills, fragment.check, setup_.model,
                                sm_, mode, &lower_cache_);
  vm_->ProgramGrew(ar.continued, ar.main_continued);
  for (uint32_t site = ar.first_site; site < program_.sites.size(); ++site) r.sites.push_back(site);
  SourcePos pos;
  pos.line = 1;
  std::string_view first = sm_.File(file).LineText(1);
  vm_->EmitInput(
      true,
      whole_task ? fmt::format("#{}: a task of {} lines", fragments_, sm_.File(file).LineCount())
                 : fmt::format("#{}: {}", fragments_, first),
      pos);
  r.message = "accepted";
  return r;
}

}  // namespace ilmr
