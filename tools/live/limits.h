// The limits of the live interpreter (ilmr-run --live / --listen), with
// their reasons; the planner link's JSON-RPC limits are tools/rpc/limits.h's,
// ilmr-mcp's tools/mcp/limits.h's, the language's grammar/limits.h's.
#pragma once

#include <cstddef>

namespace ilmr::limits {

// VM events kept for `subscribe` from an earlier tick.
inline constexpr size_t kLiveEventHistory = 65536;

}  // namespace ilmr::limits
