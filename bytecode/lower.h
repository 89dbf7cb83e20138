// Lowering: the checked AST to a Program (bytecode/program.h) whose blocks
// make the command-block structure explicit. The main block forks one Plain
// block per top-level block of the task; `if` and `while` become If and While
// blocks forked where they stand; each skill the task reaches becomes one
// Skill block (lowered once, on its first call). Argument expressions of
// commands are separate code ranges after the blocks that use them.
// The exact shapes are in bytecode/README.md.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>

#include "bytecode/program.h"
#include "frontend/ast.h"
#include "frontend/checker.h"
#include "frontend/skills.h"
#include "grammar/source.h"
#include "model/robot_model.h"

namespace ilmr {

// Precondition: Check() gave no errors for `task` with `skills` and `model`.
Program Lower(const Ast& task, const SkillTable& skills, const CheckResult& check,
              const RobotModel& model, const SourceManager& sm);

// Incremental lowering for the live interpreter. `fragment` holds new
// top-level lines, checked (with the same skill table) against the running
// task. Nothing already in `program` moves: code, pools and tables only grow,
// and the only field of an existing entry that changes is one
// BlockInfo::next (from kNone to a new block).
//   JoinCurrent: the fragment's first block continues the current top-level
//     block (the one the main block forked last): a new Plain block holding
//     its statements becomes the `next` of the end of that block's chain.
//   NewBlock: the first block, like every further block of the fragment,
//     becomes a new concurrent top-level block.
// New concurrent blocks are forked by a new Plain block (`Fork b…; End`)
// linked as the `next` of the end of the main block's chain. With no current
// block yet, JoinCurrent acts as NewBlock.
enum class AppendMode : uint8_t { JoinCurrent, NewBlock };
struct AppendResult {
  uint32_t first_block = 0;         // blocks[first_block..] are new
  uint32_t first_site = 0;          // sites[first_site..] are new
  uint32_t first_code = 0;          // code[first_code..] is new
  uint32_t continued = kNone;       // block whose `next` now is the joined block
  uint32_t main_continued = kNone;  // main-chain block whose `next` was set
};
// What LowerAppend remembers between calls on one Program (interned names,
// constants, the current block and chain ends), so that appending a line
// costs what the line costs, not what the program costs. Optional: without
// one LowerAppend rebuilds it from the Program (linear in its size). A cache
// serves one Program, which may only grow between calls.
struct LowerCache {
  std::unordered_map<std::string, uint32_t> variables, strings, files, skills;
  std::unordered_map<uint64_t, uint32_t> constants;
  size_t synced_variables = 0, synced_strings = 0, synced_files = 0, synced_constants = 0,
         synced_skills = 0;
  bool located = false;
  uint32_t current = kNone;       // the current top-level block
  uint32_t current_tail = kNone;  // the end of its chain
  uint32_t main_tail = kNone;     // the end of the main block's chain
};
AppendResult LowerAppend(Program& program, const Ast& fragment, const SkillTable& skills,
                         const CheckResult& check, const RobotModel& model, const SourceManager& sm,
                         AppendMode mode, LowerCache* cache = nullptr);

}  // namespace ilmr
