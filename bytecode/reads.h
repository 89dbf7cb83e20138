// Which variables a program reads: what makes a command's outcome something
// the task can see (ILMR-NOTES "Failures": a failure the task can read is the
// task's to handle), and what a guard watches (a one-shot reading under a
// watching guard stays live). Read from the code through the opcode table.
#pragma once

#include <cstdint>
#include <vector>

#include "bytecode/program.h"

namespace ilmr {

// The variables the instructions of p.code in [begin, end) read: a field in
// an expression or a condition (LoadV), a comparison of two variables (EqVar,
// NeVar) or a wait (WaitVar), in the order they appear, repeats included.
// Stops at a word that is no opcode or an instruction cut off by `end` (the
// verifier refuses both).
std::vector<uint32_t> VariablesReadIn(const Program& p, uint32_t begin, uint32_t end);

// The variables an `if` block's guard reads: its condition, from the
// block's entry up to its PollF (`if(cond)`: L: <cond> PollF L). Empty for
// any other block or a block without one.
std::vector<uint32_t> GuardReads(const Program& p, uint32_t block);

// By variable index: whether the program reads it anywhere — in its code
// (VariablesReadIn over all of it, the argument expressions included) or as
// a whole variable given to a command (SiteArg::Kind::Variable).
std::vector<bool> VariablesRead(const Program& p);

}  // namespace ilmr
