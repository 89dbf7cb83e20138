// Record and replay of a simulated run (ilmr-run --record FILE, --replay
// FILE): a record holds everything the run depends on — the task's text
// (or image bytes), the robot model and world (a bundled name, or the
// file's text), the user's skill files, the seed, --max-time and the
// injected faults — and, to check a replay against, a 64-bit FNV-1a hash of
// every row of the per-tick trace (--trace) and of every VM event line
// (--events, file paths cut to their base name), and the run's report. A
// replay writes the inputs into a private folder, runs them through the
// same code path (RunTask) and compares: identical means every trace row
// and event line is byte-for-byte the recorded one (the simulation is
// deterministic for a seed); otherwise it says the first row or event that
// differs, with its tick. The replayed events, notes and report name the
// recorded paths of the inputs (RunOptions::shown_paths), not the private
// folder; a field of the wrong type is refused naming the field and what it
// holds. The file is one JSON object (format "ilmr-run-record", version 1;
// docs/RELIABILITY.md). Live input
// (--live, --listen) is not recorded: those runs cannot be recorded yet.
#pragma once

#include <iosfwd>
#include <string>

#include "tools/run/run_session.h"

namespace ilmr::tools {

// Runs `opts` like RunTask and writes the record to `path`. A failed write
// sets s.output_error (exit 2).
RunSummary RecordTask(const RunOptions& opts, const std::string& path, std::ostream& err);

struct ReplayResult {
  bool ok = false;         // the record was read and the run ran
  std::string error;       // why not (CliBadReplay)
  bool identical = false;  // every trace row and event line as recorded
  std::string difference;  // the first one that differs, when not identical
  size_t trace_rows = 0, events = 0;
  RunSummary summary;
  RunOptions options;  // what the record ran (paths inside the replay folder)
};

// Replays the record at `path`. `outputs` may name --trace, --events,
// --plot and --report files for the replayed run.
ReplayResult ReplayTask(const std::string& path, const RunOptions& outputs, std::ostream& err);

}  // namespace ilmr::tools
