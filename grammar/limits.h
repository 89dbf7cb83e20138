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
// Instructions one budget account may run in one tick (VmConfig::
// instructions_per_tick), so a pure arithmetic while loop cannot starve the
// scheduler. The account is the outermost enclosing while's fiber for all
// work inside a while (its body blocks, nested whiles, skill calls), else the
// fiber itself (vm.h, Fiber::budget_fiber); it yields only at a backward jump.
inline constexpr uint32_t kInstructionsPerTick = 10000;
// The runaway detector (BAD-INPUTS S-11): a loop account that yields at the
// instruction budget this many ticks in a row (60 s at kTickHz) is halted with
// RunRunawayLoop. A loop that waits for anything (a movement, a timer, a
// variable) does not spend its budget in that tick and starts counting anew.
inline constexpr uint32_t kRunawayTicks = 6000;
// Warnings one ROBO.INI file may produce before the loader gives up on the
// rest of it: a binary file must yield a short report, not one per byte.
inline constexpr size_t kMaxModelWarnings = 100;
// Diagnostics one run of a tool keeps (clang's -ferror-limit, the ROBO.INI
// rule above): 10^5 stray `endif` must give a short report, not 10^5 lines.
// Past it they are still counted (ErrorCount) and one closing note says how
// many more there were.
inline constexpr size_t kMaxDiagnostics = 200;

// Value-stack depth of one fiber: the one limit the bytecode verifier checks
// statically and the VM enforces at run time (a fiber's stack grows up to
// it), so an image the verifier accepts cannot overflow when it runs. A
// skill call pushes at most kMaxArguments values and an expression at most
// kMaxExprDepth + 1, so 512 is ample and bounds a fiber.
inline constexpr uint32_t kMaxStackDepth = 512;
// Fibers (running blocks) alive at once in one VM: a runaway loop of forks
// ends with a runtime error instead of eating memory (a task has a few
// hundred blocks at most).
inline constexpr size_t kMaxFibers = 100000;
// A program image (.ilmrb) is refused beyond this size before it is parsed;
// a 16 MiB task lowers to far less.
inline constexpr size_t kMaxImageBytes = 64u << 20;

// ---- reliability and safety (issue 10) -----------------------------------
// (A world's and a map's limits are simulator/limits.h's; the live
// interpreter's tools/live/limits.h's, JSON-RPC's tools/rpc/limits.h's,
// ilmr-mcp's tools/mcp/limits.h's.)
// Commands one tick may start (all fibers together). A loop that starts a
// command per iteration started ~1,400 a tick under the instruction budget
// and a simulated second cost seconds; past the limit the starting fiber
// yields to the next tick (the run is told once, in the trace and summary).
// A task's tick starts a few dozen at most.
inline constexpr uint32_t kMaxCommandStartsPerTick = 256;
// The most a robot model's defaults allow when no valid file was read
// (ROBO.INI missing or rejected: the "degraded" model): m/s.
inline constexpr double kDegradedMaxSpeed = 0.2;

// ---- defaults (issue 16) ----
// The rate of the command loop, Hz: the VM's tick and the simulator's
// physics step (the seed's 100 Hz loop; waits are whole ticks of it).
inline constexpr double kTickHz = 100;

}  // namespace ilmr::limits
