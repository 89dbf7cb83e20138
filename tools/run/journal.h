// The run journal (`ilmr-run --journal FILE`, BAD-INPUTS H-14): a small JSON
// file that says what this process is running. It is rewritten atomically
// (a temporary file renamed over it) when a run starts, about once a second
// of robot time while it runs, and when it ends. A power loss or a crash
// leaves it saying "running", so the next ilmr-run given the same FILE
// finds it: it keeps it as the crash record (FILE.crashed; the records of
// earlier crashes move to FILE.crashed.1 … FILE.crashed.4, the last
// kCrashRecordsKept in all), warns (RunPreviousRunDidNotEnd) and starts idle. Anything at
// FILE that is not a journal is refused, never moved; FILE.lock, held while
// a run goes, keeps a second run off the same journal. Nothing of
// the earlier run is resumed; it runs the task it was given, from a drive at
// zero. The journal holds wall-clock time and the process id, never anything
// the run reads, so a run with a journal is the same run as one without.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "grammar/result.h"

namespace ilmr::tools {

// What a journal says (docs/RELIABILITY.md, H-14).
struct JournalRecord {
  std::string state;  // "running" or "ended"
  std::string task, robot, world;
  long pid = 0;
  std::string started;  // UTC, ISO 8601
  double t = 0;         // s of robot time when last written
  std::string outcome;  // when ended: "completed" or why not
};

// How many crash records one journal keeps: one per crash, the newest at
// FILE.crashed, older ones numbered up to FILE.crashed.4 (bounded, so a
// robot that crashes again and again does not fill its disk).
inline constexpr int kCrashRecordsKept = 5;

// The path of crash record `n` of `journal` (0 the newest: FILE.crashed;
// then FILE.crashed.1 …).
std::string CrashRecordPath(const std::string& journal, int n);
// Moves the journal at `journal` to FILE.crashed, the older records one
// number up (the oldest past kCrashRecordsKept is replaced); the new
// record's path, or why it could not be kept.
Result<std::string> KeepCrashRecord(const std::string& journal);

class RunJournal {
 public:
  // Starts the journal of this run at `path`. When the journal there says
  // "running", it is kept as the newest crash record (KeepCrashRecord) and
  // `*previous` says so
  // (RunPreviousRunDidNotEnd, with its [Id]); else `*previous` is left
  // empty. An error when `path` holds anything but a journal, another run
  // holds it, or it cannot be written.
  static Result<RunJournal> Begin(const std::string& path, JournalRecord run,
                                  std::string* previous);
  RunJournal(RunJournal&& o) noexcept;
  RunJournal(const RunJournal&) = delete;
  RunJournal& operator=(const RunJournal&) = delete;
  RunJournal& operator=(RunJournal&&) = delete;
  ~RunJournal();
  // The run is at `t` (s of robot time): rewritten at most once a second of t.
  void Beat(double t);
  // The run ended: written with its outcome. False when the write failed.
  bool End(std::string_view outcome, double t);
  const std::string& Path() const { return path_; }

  // The record a journal file holds, or why it cannot be read.
  static Result<JournalRecord> Read(const std::string& path);

 private:
  RunJournal(std::string path, JournalRecord run, int lock)
      : path_(std::move(path)), run_(std::move(run)), lock_(lock) {}
  // Rewrites the journal; `durable`: flushed to the disk first.
  bool Write(bool durable);

  std::string path_;
  JournalRecord run_;
  int lock_ = -1;  // FILE.lock, flock'd while this run goes
  double next_beat_ = 1;
};

}  // namespace ilmr::tools
