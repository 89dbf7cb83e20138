// Fuzz target `journal`: bytes at the path of `ilmr-run --journal FILE` →
// RunJournal::Read, then RunJournal::Begin as a new run would, then its end.
// Properties: never a crash or an uncaught exception (a field of another
// type must not throw); what Read accepts says "running" or "ended" with a
// finite time; Begin refuses what Read refuses and leaves those bytes as
// they were; a journal that said "running" is kept as FILE.crashed with
// the same bytes and a warning; a journal Begin accepts reads back as this
// run, "running", and after End as "ended".
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "fuzz_stack.h"
#include "tests/common/temp_dir.h"
#include "tools/run/journal.h"

namespace {

namespace fs = std::filesystem;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The process's folder for the journal, removed at exit.
const std::string& Dir() {
  static const ilmr::test::TempDir dir("ilmr-fuzz-journal");
  static const std::string path = dir.Path().string();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using ilmr::fuzz::Violation;
  using ilmr::tools::JournalRecord;
  using ilmr::tools::RunJournal;
  const std::string path = Dir() + "/run.journal";
  std::error_code ec;
  fs::remove(path + ".crashed", ec);
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << bytes;
  }
  auto read = RunJournal::Read(path);
  if (read) {
    if (read->state != "running" && read->state != "ended") Violation("a state Read should refuse");
    if (!std::isfinite(read->t)) Violation("a non-finite time");
  }
  JournalRecord run;
  run.task = "fuzz.ilmr";
  run.robot = "moro";
  run.world = "open";
  std::string previous;
  auto journal = RunJournal::Begin(path, run, &previous);
  if (!read) {
    if (journal) Violation("Begin accepted what Read refused");
    if (Slurp(path) != bytes) Violation("a refused file was changed");
    return 0;
  }
  if (!journal) Violation("Begin refused a journal: " + journal.error());
  if (read->state == "running") {
    if (previous.empty()) Violation("a journal left running was not reported");
    if (Slurp(path + ".crashed") != bytes) Violation("the crash record differs from the journal");
  } else if (!previous.empty()) {
    Violation("an ended journal was reported as a crash");
  }
  auto now = RunJournal::Read(path);
  if (!now || now->state != "running" || now->task != "fuzz.ilmr")
    Violation("the new journal does not read back as this run");
  if (!journal->End("completed", 1.5)) Violation("End failed");
  auto ended = RunJournal::Read(path);
  if (!ended || ended->state != "ended" || ended->outcome != "completed")
    Violation("the ended journal does not read back");
  return 0;
}
