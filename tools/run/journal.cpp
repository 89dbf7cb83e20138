// The run journal (journal.h).
#include "tools/run/journal.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <nlohmann/json.hpp>

#include "grammar/diagnostics.h"

namespace ilmr::tools {
namespace {

constexpr int kJournalVersion = 1;

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string Warning(const JournalRecord& r, const std::string& crashed) {
  const std::string text = fmt::format(fmt::runtime(Info(DiagId::RunPreviousRunDidNotEnd).tmpl),
                                       r.task.empty() ? "?" : r.task, r.pid,
                                       r.started.empty() ? "?" : r.started, r.t, crashed);
  return fmt::format("{} [{}]", text, Info(DiagId::RunPreviousRunDidNotEnd).name);
}

}  // namespace

std::string CrashRecordPath(const std::string& journal, int n) {
  return n == 0 ? journal + ".crashed" : fmt::format("{}.crashed.{}", journal, n);
}

Result<std::string> KeepCrashRecord(const std::string& journal) {
  // The older records move up one number (the oldest one past the bound is
  // replaced); a record that is not there is no error.
  for (int n = kCrashRecordsKept - 1; n > 0; --n) {
    const std::string from = CrashRecordPath(journal, n - 1), to = CrashRecordPath(journal, n);
    if (std::rename(from.c_str(), to.c_str()) != 0 && errno != ENOENT) {
      return Error{fmt::format("cannot keep the crash record `{}`: {}", to, std::strerror(errno))};
    }
  }
  const std::string crashed = CrashRecordPath(journal, 0);
  if (std::rename(journal.c_str(), crashed.c_str()) != 0) {
    return Error{
        fmt::format("cannot keep the crash record `{}`: {}", crashed, std::strerror(errno))};
  }
  return crashed;
}

Result<JournalRecord> RunJournal::Read(const std::string& path) {
  auto text = ReadFile(path);
  if (!text) return Error{text.error()};
  const nlohmann::json j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  // Every field is type-checked before it is read: nlohmann's value() and
  // get() throw on another type, and a file at FILE may hold anything.
  const auto version = j.is_object() ? j.find("ilmr_journal") : j.end();
  if (version == j.end() || !version->is_number_integer() ||
      version->get<int64_t>() != kJournalVersion)
    return Error{"not an ilmr-run journal"};
  JournalRecord r;
  auto str = [&](const char* key, std::string& out) {
    if (auto it = j.find(key); it != j.end() && it->is_string()) out = it->get<std::string>();
  };
  str("state", r.state);
  str("task", r.task);
  str("robot", r.robot);
  str("world", r.world);
  str("started", r.started);
  str("outcome", r.outcome);
  if (auto it = j.find("pid"); it != j.end() && it->is_number_integer()) r.pid = it->get<long>();
  if (auto it = j.find("t"); it != j.end() && it->is_number()) {
    const double t = it->get<double>();
    if (std::isfinite(t)) r.t = t;
  }
  if (r.state != "running" && r.state != "ended") return Error{"not an ilmr-run journal"};
  return r;
}

Result<RunJournal> RunJournal::Begin(const std::string& path, JournalRecord run,
                                     std::string* previous) {
  previous->clear();
  // One run per journal: a lock beside it, held while the run goes and
  // released by the kernel however the process ends (so a crash never
  // leaves it taken, and a reused pid means nothing).
  const std::string lock_path = path + ".lock";
  const int lock = open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock < 0)
    return Error{fmt::format("cannot write the journal `{}`: {}", path, std::strerror(errno))};
  if (flock(lock, LOCK_EX | LOCK_NB) != 0) {
    close(lock);
    return Error{
        fmt::format("the journal `{}` belongs to a run still going; give each run its own", path)};
  }
  RunJournal journal(path, std::move(run), lock);
  // Only ever a journal is moved aside: anything else at the path (a
  // directory, a FIFO, a device, a file that is not a journal) is refused.
  struct stat st {};
  if (lstat(path.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode)) {
      return Error{fmt::format("the journal `{}` is {}, not a journal file", path,
                               S_ISDIR(st.st_mode)    ? "a directory"
                               : S_ISFIFO(st.st_mode) ? "a FIFO"
                               : S_ISLNK(st.st_mode)  ? "a symbolic link"
                                                      : "a device or socket")};
    }
    auto old = Read(path);
    if (!old) {
      return Error{fmt::format("`{}` is not an ilmr-run journal ({}); give another path", path,
                               old.error())};
    }
    if (old->state == "running") {
      // The earlier process ended without writing its end: a crash, a
      // kill or a power loss.
      auto crashed = KeepCrashRecord(path);
      if (!crashed) return Error{crashed.error()};
      *previous = Warning(*old, *crashed);
    }
  }
  journal.run_.state = "running";
  journal.run_.pid = static_cast<long>(getpid());
  journal.run_.started = UtcNow();
  journal.run_.t = 0;
  if (!journal.Write(/*durable=*/true))
    return Error{fmt::format("cannot write the journal `{}`: {}", path, std::strerror(errno))};
  return journal;
}

RunJournal::RunJournal(RunJournal&& o) noexcept
    : path_(std::move(o.path_)), run_(std::move(o.run_)), lock_(o.lock_), next_beat_(o.next_beat_) {
  o.lock_ = -1;
}

RunJournal::~RunJournal() {
  if (lock_ >= 0) close(lock_);
}

void RunJournal::Beat(double t) {
  if (t < next_beat_) return;
  next_beat_ = std::floor(t) + 1;
  run_.t = t;
  // A missed beat only makes the record older; no fsync here (the control
  // loop must not wait for the disk), the rename keeps it whole.
  (void)Write(/*durable=*/false);
}

bool RunJournal::End(std::string_view outcome, double t) {
  run_.state = "ended";
  run_.outcome = std::string(outcome);
  run_.t = t;
  return Write(/*durable=*/true);
}

bool RunJournal::Write(bool durable) {
  nlohmann::json j{{"ilmr_journal", kJournalVersion},
                   {"state", run_.state},
                   {"task", run_.task},
                   {"robot", run_.robot},
                   {"world", run_.world},
                   {"pid", run_.pid},
                   {"started", run_.started},
                   {"t", run_.t}};
  if (!run_.outcome.empty()) j["outcome"] = run_.outcome;
  // Written whole (flushed to the disk at the start and the end) and renamed
  // over the journal, so a power loss leaves the old record or the new one,
  // never half of one.
  const std::string tmp = path_ + ".tmp";
  const std::string text = j.dump() + '\n';
  const int fd = open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = EIO;
      break;
    }
    done += static_cast<size_t>(n);
  }
  bool ok = done == text.size() && (!durable || fsync(fd) == 0);
  int saved = errno;
  if (close(fd) != 0 && ok) ok = false, saved = errno;
  if (ok && std::rename(tmp.c_str(), path_.c_str()) != 0) ok = false, saved = errno;
  if (!ok) {
    std::remove(tmp.c_str());
    errno = saved;
  }
  return ok;
}

}  // namespace ilmr::tools
