// The engine of the live interpreter (tools/live: the REPL of `ilmr-run
// --live` and the planner link of `--listen` drive it): a running program
// that grows a line at a time, as the seed's interpreter does. Each line goes
// through the compile pipeline's ParseAndCheck (bytecode/compile.h) against
// the session's TaskSetup, then LowerAppend, and gets an immediate answer: accepted (lowered with
// LowerAppend and running from the next tick), pending (an `if`/`while`/`check` opened and not yet
// closed: more lines are needed), or rejected (with the diagnostics). A line at the top level joins
// the current block; an empty line makes the next one start a new concurrent block. `stop`, `cont`
// and `break[(…)]` typed alone act at once on the whole task rather than waiting for the current
// block's cursor. While a priority block runs, input is refused (RunInputRefused).
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "bytecode/compile.h"
#include "bytecode/lower.h"
#include "bytecode/program.h"
#include "frontend/skills.h"
#include "grammar/diagnostics.h"
#include "grammar/enum_names.h"
#include "grammar/source.h"
#include "model/robot_model.h"
#include "vm/vm.h"

namespace ilmr {

// A fed line's status as the link and the MCP server report it.
// clang-format off
#define ILMR_LINE_STATUSES(X) X(Accepted, "accepted") X(Pending, "held") X(Rejected, "rejected")
// clang-format on
enum class LineStatus : uint8_t { ILMR_LINE_STATUSES(ILMR_ENUMERATOR) };
inline constexpr std::string_view kLineStatusNames[] = {ILMR_LINE_STATUSES(ILMR_ENUM_NAME)};

struct LineResult {
  LineStatus status = LineStatus::Accepted;
  std::vector<Diagnostic> diagnostics;  // errors for Rejected; warnings otherwise
  std::string message;                  // one line for the user
  // Accepted: the call sites (Program::sites indices) the input added, in
  // source order: the ids its commands carry in the trace (Event::site).
  std::vector<uint32_t> sites;
  // The fragment the input became (positions in `diagnostics` are in it).
  FileId file = kNoFile;
};

class LiveSession {
 public:
  LiveSession(const CommandRegistry& registry, RobotModel model, SkillTable skills,
              VmConfig config = {});
  LiveSession(const CommandRegistry& registry, TaskSetup setup, VmConfig config = {});
  // On a VM of the caller's (a host::RobotStack's, made with `live`), which
  // outlives the session.
  LiveSession(Vm& vm, TaskSetup setup);
  ~LiveSession();

  // One line of input, without its newline.
  LineResult Feed(std::string_view line);
  // A whole task (`ilmr-run --live --task FILE`, the planner link's `load`):
  // checked as one unit and, when it has no errors, started as new
  // concurrent blocks; an open if/while in it is an error, not held. Lines
  // held by Feed are dropped first.
  LineResult FeedTask(std::string_view text);
  // Lines held for an open if/while/check (empty when none).
  const std::string& Held() const { return pending_; }
  void Tick() { vm_->Tick(); }
  Vm& Machine() { return *vm_; }
  const Program& Prog() const { return program_; }
  const SourceManager& Sources() const { return sm_; }
  const TaskSetup& Setup() const { return setup_; }

 private:
  void Start(Vm& vm);
  LineResult Accept(std::string text, bool whole_task);
  bool IsImmediateControl(const struct Ast& fragment);
  LineResult Reject(std::vector<Diagnostic> diags, std::string message);

  TaskSetup setup_;
  SourceManager sm_;
  Program program_;
  // LowerAppend's memory of program_ (which only grows), so a line costs
  // what the line costs.
  LowerCache lower_cache_;
  std::unique_ptr<Vm> owned_;  // the session's own VM, when not given one
  Vm* vm_ = nullptr;
  std::string pending_;     // lines of an unclosed if/while/check
  bool new_block_ = false;  // an empty line came: the next line starts a block
  uint32_t fragments_ = 0;
};

}  // namespace ilmr
