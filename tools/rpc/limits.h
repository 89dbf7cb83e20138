// The limits of JSON-RPC over a socket (the planner link of `ilmr-run
// --listen` serves them, ilmr-mcp's attach reads by them), each with its
// reason (Lua's MAXVARS); tests sit at each limit and one past it. The
// language's own limits are grammar/limits.h's.
#pragma once

#include <cstddef>

namespace ilmr::limits {

// One JSON-RPC message is one line of at most this many bytes; a `load` of a
// larger task is refused (start it with --task instead). 1 MiB holds a task
// of ~20,000 lines.
inline constexpr size_t kMaxRpcMessageBytes = 1u << 20;
// Bytes queued for one client that does not read; past it the client is
// dropped rather than buffered without bound (a subscriber to every event
// of a busy robot writes ~100 KiB/s).
inline constexpr size_t kMaxRpcBacklogBytes = 4u << 20;
// A message left half-written this long (no newline) gets an error reply
// and is discarded, so a stuck client cannot hold a partial message forever.
inline constexpr int kRpcPartialMessageMs = 2000;
// Clients connected at once (one controls, the others watch).
inline constexpr size_t kMaxRpcClients = 16;

}  // namespace ilmr::limits
