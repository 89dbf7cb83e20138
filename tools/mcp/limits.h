// The limits of ilmr-mcp, the Model Context Protocol server (docs/MCP.md),
// each with its reason (Lua's MAXVARS); tests sit at each limit and one past
// it. The language's own limits are grammar/limits.h's, the planner link's
// tools/rpc/limits.h's.
#pragma once

#include <cstddef>

namespace ilmr::limits {

// One MCP message (a stdio line or an HTTP request body). A task text of
// kMaxMcpTaskBytes JSON-escaped fits with room for the envelope; a larger
// message is answered with an error and skipped in bounded chunks.
inline constexpr size_t kMaxMcpMessageBytes = 4u << 20;
// The task text of check_task / simulate_task and a live session's task:
// what the planner link's `load` takes (tools/rpc/limits.h's
// kMaxRpcMessageBytes), ~20,000 lines.
inline constexpr size_t kMaxMcpTaskBytes = 1u << 20;
// Live sessions open at once over all clients: each is a simulated robot
// ticked at 100 Hz on a machine the agent shares.
inline constexpr size_t kMaxMcpLiveSessions = 4;
// MCP clients (Streamable HTTP sessions) at once.
inline constexpr size_t kMaxMcpClients = 16;
// Virtual time one simulate_task may run (its `max_time`): ~1 min of CPU
// at most, so a looping task cannot hold the server.
inline constexpr double kMaxMcpSimTime = 3600;
// Robot time a live session may run before it is stopped (controlled) and
// ended: an abandoned session does not drive for ever.
inline constexpr double kMaxMcpSessionTime = 3600;
// Seconds without a call on a live session before its robot is brought to a
// controlled stop (--silence-timeout may shorten it, never lengthen it past
// kMaxMcpSilenceS).
inline constexpr double kMcpSilenceS = 60;
inline constexpr double kMaxMcpSilenceS = 3600;
// Events one live session keeps between two calls; older ones are dropped
// and the next answer says how many.
inline constexpr size_t kMaxMcpPendingEvents = 4096;

}  // namespace ilmr::limits
