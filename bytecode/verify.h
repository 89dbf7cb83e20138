// The bytecode verifier: checks a Program before anything runs it, so the VM
// may trust every index, jump target and stack depth. It rejects unknown
// opcodes, truncated instructions, operands out of range, jumps outside their
// block or off an instruction boundary, blocks that do not end in End/Jmp,
// Ret outside argument expressions, inconsistent or overflowing stack depths,
// call sites the catalog does not know, non-finite constants, a block tree
// that is not a tree (every block forked once, from main or one skill),
// skill calls with the wrong argument count, and recursive skills.
#pragma once

#include "bytecode/program.h"
#include "grammar/result.h"

namespace ilmr {

struct Verified {};

// Ok, or the first problem found, e.g.
// "block 2 (while) code 17: `JmpF` target 99 is outside the block's code 12…30".
Result<Verified> Verify(const Program& program);

}  // namespace ilmr
