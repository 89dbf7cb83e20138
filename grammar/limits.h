// Every limit of the toolchain, named once with the reason beside it (Lua's
// MAXVARS). Tests sit at each limit and one past it.
#pragma once

#include <cstddef>
#include <cstdint>

namespace ilmr::limits {

// A task line is a sentence of English; 4 KiB leaves room for generated
// createpath() calls while keeping a runaway line from eating memory.
inline constexpr size_t kMaxLineBytes = 4096;
// A source file a person or planner writes; larger input is refused whole.
inline constexpr size_t kMaxSourceBytes = 16u << 20;
// if/while nesting; the parser recurses per level, and 10,000-deep input must
// get one diagnostic, not a stack overflow.
inline constexpr int kMaxNesting = 64;
// Expression nesting (parentheses and unary operators) for the same reason.
inline constexpr int kMaxExprDepth = 64;
// Arguments of one command; createpath(name, x1, y1, ...) is the longest.
inline constexpr size_t kMaxArguments = 256;
// Skill calls nested inside skills at run time (recursion is a static error).
inline constexpr int kMaxSkillDepth = 32;
// Distinct global variables of one program.
inline constexpr size_t kMaxVariables = 65535;
// Instructions one fiber may run in one tick before it yields, so a pure
// arithmetic while loop cannot starve the scheduler.
inline constexpr uint32_t kInstructionsPerTick = 10000;
// Warnings one ROBO.INI file may produce before the loader gives up on the
// rest of it: a binary file must yield a short report, not one per byte.
inline constexpr size_t kMaxModelWarnings = 100;
// Diagnostics one run of a tool keeps (clang's -ferror-limit, the ROBO.INI
// rule above): 10^5 stray `endif` must give a short report, not 10^5 lines.
// Past it they are still counted (ErrorCount) and one closing note says how
// many more there were.
inline constexpr size_t kMaxDiagnostics = 100;

// Value-stack depth of one fiber, checked statically by the bytecode
// verifier: a skill call pushes at most kMaxArguments values and an
// expression at most kMaxExprDepth + 1, so 512 is ample and bounds a fiber.
inline constexpr uint32_t kMaxStackDepth = 512;
// A program image (.ilmrb) is refused beyond this size before it is parsed;
// a 16 MiB task lowers to far less.
inline constexpr size_t kMaxImageBytes = 64u << 20;

}  // namespace ilmr::limits
