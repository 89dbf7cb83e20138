// The run journal (journal.h).
#include "tools/run/journal.h"

#include <fcntl.h>
#include <fmt/format.h>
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

Result<JournalRecord> RunJournal::Read(const std::string& path) {
  auto text = ReadFile(path);
  if (!text) return Error{text.error()};
  const nlohmann::json j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || j.value("ilmr_journal", 0) != kJournalVersion)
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
  if (access(path.c_str(), F_OK) == 0) {
    auto old = Read(path);
    if (!old || old->state == "running") {
      // The earlier process ended without writing its end: a crash or a
      // power loss (or the file is not a journal: kept all the same).
      const std::string crashed = path + ".crashed";
      if (std::rename(path.c_str(), crashed.c_str()) != 0) {
        return Error{
            fmt::format("cannot keep the crash record `{}`: {}", crashed, std::strerror(errno))};
      }
      *previous =
          old ? Warning(*old, crashed)
              : fmt::format("the journal `{}` cannot be read ({}); it is kept as `{}` [{}]", path,
                            old.error(), crashed, Info(DiagId::RunPreviousRunDidNotEnd).name);
    }
  }
  run.state = "running";
  run.pid = static_cast<long>(getpid());
  run.started = UtcNow();
  run.t = 0;
  RunJournal journal(path, std::move(run));
  if (!journal.Write())
    return Error{fmt::format("cannot write the journal `{}`: {}", path, std::strerror(errno))};
  return journal;
}

void RunJournal::Beat(double t) {
  if (t < next_beat_) return;
  next_beat_ = std::floor(t) + 1;
  run_.t = t;
  (void)Write();  // a missed beat only makes the record older
}

bool RunJournal::End(std::string_view outcome, double t) {
  run_.state = "ended";
  run_.outcome = std::string(outcome);
  run_.t = t;
  return Write();
}

bool RunJournal::Write() {
  nlohmann::json j{{"ilmr_journal", kJournalVersion},
                   {"state", run_.state},
                   {"task", run_.task},
                   {"robot", run_.robot},
                   {"world", run_.world},
                   {"pid", run_.pid},
                   {"started", run_.started},
                   {"t", run_.t}};
  if (!run_.outcome.empty()) j["outcome"] = run_.outcome;
  // Written whole, flushed to the disk and renamed over the journal, so a
  // power loss leaves the old record or the new one, never half of one.
  const std::string tmp = path_ + ".tmp";
  const std::string text = j.dump() + '\n';
  const int fd = open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return false;
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  const bool ok = done == text.size() && fsync(fd) == 0;
  const int saved = errno;
  if (close(fd) != 0 || !ok) {
    errno = ok ? errno : saved;
    std::remove(tmp.c_str());
    return false;
  }
  return std::rename(tmp.c_str(), path_.c_str()) == 0;
}

}  // namespace ilmr::tools
