// `ilmr-run --live` / `--listen`: the loop that runs the live robot paced to
// the wall clock (one VM tick per tick period) and, between ticks, serves
// the REPL and the planner link on one thread with poll(), so input is
// handled as soon as it arrives and nothing a client does can hold a tick.
// It ends on `:quit` (or Ctrl-D / Ctrl-C, SIGTERM), at the end of scripted
// input once nothing runs, always with a controlled stop first: the robot is
// brought to rest before the process exits.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>

#include "tools/live/live_robot.h"
#include "tools/live/planner_link.h"

namespace ilmr::live {

struct HostOptions {
  LiveOptions robot;
  bool repl = false;                // --live: read lines from standard input
  std::optional<LinkOptions> link;  // --listen
  double max_rest_wait = 30;        // s of robot time :quit waits for the robot to stand still
};

// Runs until quit; returns the exit status (0: ended at rest; 1: the robot
// did not come to rest or collided; 2: it could not start).
int RunLive(const HostOptions& opts, std::ostream& err);

}  // namespace ilmr::live
