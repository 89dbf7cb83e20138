// The REPL (repl.h).
#include "tools/live/repl.h"

#include <editline/readline.h>
#include <fmt/format.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "grammar/ascii.h"
#include "grammar/command_catalog.h"
#include "grammar/geometry.h"
#include "tools/live/json_forms.h"

namespace ilmr::live {
namespace {

Repl* g_repl = nullptr;  // libedit's callbacks are plain functions
bool g_line_done = false;

// The words completion offers (catalog, keywords, the program's variables
// and the loaded skills), lowercase and sorted.
std::vector<std::string> g_words;

const char* const kKeywords[] = {"if",    "endif",    "while",    "endwhile",
                                 "check", "checkend", "priority", "highest"};
const char* const kReplCommands[] = {":status", ":reset", ":help", ":quit"};

std::string Trim(std::string_view s) {
  size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  size_t e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

char* Generate(const char* text, int state) {
  static size_t next = 0;
  if (state == 0) next = 0;
  const std::string prefix = AsciiLower(text);
  while (next < g_words.size()) {
    const std::string& w = g_words[next++];
    if (w.compare(0, prefix.size(), prefix) == 0) return strdup(w.c_str());
  }
  return nullptr;
}

char** Complete(const char* text, int start, int end) {
  (void)start;
  (void)end;
  if (g_repl == nullptr) return nullptr;
  rl_attempted_completion_over = 1;  // never fall back to file names
  return rl_completion_matches(text, Generate);
}

void OnLine(char* line) {
  if (g_repl == nullptr) return;
  if (line == nullptr) {  // Ctrl-D
    fputs("\n", stdout);
    g_repl->RequestQuit();
    return;
  }
  if (*line != 0) add_history(line);
  g_repl->HandleLine(line);
  free(line);
  g_line_done = true;
}

std::string SiteList(const LiveSession& s, const std::vector<uint32_t>& sites) {
  std::string out;
  for (uint32_t site : sites) {
    if (!out.empty()) out += ", ";
    out += fmt::format("{} #{}", Spec(s.Prog().sites[site].command).name, site);
  }
  return out;
}

std::string HelpText(std::string_view topic) {
  if (!topic.empty()) {
    auto id = FindCommand(AsciiLower(topic));
    if (!id) return fmt::format("no command `{}`; :help lists them", topic);
    const CommandSpec& c = Spec(*id);
    std::string out = fmt::format("{}{}: {}\n", c.name, c.movement ? " (movement)" : "", c.help);
    for (const FormSpec& f : c.forms) out += fmt::format("  {}\n", f.syntax);
    if (!c.example.empty()) out += fmt::format("  example: {}\n", c.example);
    return out;
  }
  std::string names;
  for (const CommandSpec& c : Catalog()) names += fmt::format(" {}", c.name);
  return fmt::format(
      "Type ILMR lines; each runs at once in the current block. An empty line starts a new\n"
      "concurrent block. if/while/check lines are held until their endif/endwhile/checkend.\n"
      "stop, cont, break and break(name) act at once on the whole task.\n"
      "  :status       pose, running movement, queue, active commands, variables\n"
      "  :reset        lift a protective stop (e-stop released first); nothing resumes\n"
      "  :help [NAME]  this text, or one command's forms\n"
      "  :quit         a controlled stop, then leave (also Ctrl-D)\n"
      "Tab completes command names, keywords, variables and skills.\n"
      "Commands:{}\n",
      names);
}

}  // namespace

Repl::Repl(LiveRobot& robot, bool tty) : robot_(robot), tty_(tty) {
  g_repl = this;
  listener_ = robot_.AddListener([this](const Event& e) { OnEvent(e); });
  if (tty_) {
    rl_attempted_completion_function = Complete;
    rl_completion_append_character = '\0';
    rl_callback_handler_install("ilmr> ", OnLine);
  }
}

Repl::~Repl() {
  robot_.RemoveListener(listener_);
  if (tty_) rl_callback_handler_remove();
  g_repl = nullptr;
}

void Repl::UpdatePrompt() {}

void Repl::OnReadable() {
  if (!tty_) return ReadPlain();
  // The words of the moment, for a Tab during this read.
  g_words.clear();
  for (const CommandSpec& c : Catalog()) g_words.emplace_back(c.name);
  for (const char* k : kKeywords) g_words.emplace_back(k);
  for (const char* k : kReplCommands) g_words.emplace_back(k);
  for (const std::string& v : robot_.Session().Prog().variables) g_words.push_back(v);
  for (std::string_view s : robot_.Session().Setup().skills.Names())
    g_words.push_back(AsciiLower(s));
  std::sort(g_words.begin(), g_words.end());
  g_words.erase(std::unique(g_words.begin(), g_words.end()), g_words.end());
  g_line_done = false;
  rl_callback_read_char();
  if (g_line_done && !quit_) {
    // libedit leaves the terminal in cooked mode after a line until the
    // next key, so the kernel would echo that key before libedit draws it
    // (twice on screen). Installing the handler again puts the terminal
    // back in libedit's mode and draws the prompt at once.
    rl_callback_handler_remove();
    rl_callback_handler_install(robot_.Session().Held().empty() ? "ilmr> " : "....> ", OnLine);
  }
}

void Repl::ReadPlain() {
  char buf[4096];
  ssize_t n = read(0, buf, sizeof buf);
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return;
  if (n <= 0) {
    if (!partial_.empty()) HandleLine(std::exchange(partial_, {}));
    eof_ = true;
    return;
  }
  partial_.append(buf, static_cast<size_t>(n));
  size_t nl;
  while (!quit_ && (nl = partial_.find('\n')) != std::string::npos) {
    std::string line = partial_.substr(0, nl);
    partial_.erase(0, nl + 1);
    HandleLine(line);
  }
}

void Repl::Print(const std::string& text) {
  if (tty_) {
    // Clear the line being typed, print, then draw the prompt and the line again.
    fputs("\r\x1b[K", stdout);
    fputs(text.c_str(), stdout);
    fputs("\n", stdout);
    fflush(stdout);
    rl_forced_update_display();
  } else {
    fputs(text.c_str(), stdout);
    fputs("\n", stdout);
    fflush(stdout);
  }
}

void Repl::HandleLine(const std::string& raw) {
  ++line_no_;
  std::string line = raw;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::string trimmed = Trim(line);
  if (!trimmed.empty() && trimmed[0] == ':') {
    std::string word = AsciiLower(trimmed.substr(0, trimmed.find(' ')));
    std::string arg = Trim(trimmed.substr(word.size()));
    if (word == ":quit" || word == ":q" || word == ":exit") {
      quit_ = true;
    } else if (word == ":status") {
      fputs(StatusText().c_str(), stdout);
    } else if (word == ":reset") {
      ControlResult r = robot_.Reset();
      fmt::print("{}\n", r.done ? "reset: the protective stop is lifted; nothing resumes"
                                : "refused: " + r.why);
    } else if (word == ":help" || word == ":h") {
      fputs(HelpText(arg).c_str(), stdout);
    } else {
      fmt::print("unknown `{}`: :status, :reset, :help or :quit\n", word);
    }
    fflush(stdout);
    return;
  }
  LineResult r = robot_.Feed(line);
  const LiveSession& s = robot_.Session();
  std::string out;
  switch (r.status) {
    case LineStatus::Accepted:
      if (r.message == "new block")
        out = "new block";
      else if (r.sites.empty())
        out = r.message == "done" ? "done" : "accepted";
      else
        out = "accepted: " + SiteList(s, r.sites);
      break;
    case LineStatus::Pending:
      out = "held: " + r.message;
      break;
    case LineStatus::Rejected:
      out = "rejected: " + r.message;
      break;
  }
  for (const Diagnostic& d : r.diagnostics) out += "\n  " + DiagnosticText(s.Sources(), d);
  fmt::print("{}\n", out);
  fflush(stdout);
  UpdatePrompt();
}

std::string Repl::StatusText() const {
  StatusInfo st = robot_.Status();
  std::string out = fmt::format(
      "t={:.2f} s (tick {})  pose ({:.2f}, {:.2f}, {:.1f}°)  v={:.2f} m/s{}{}\n", st.time, st.tick,
      st.pose.x, st.pose.y, st.pose.h * kDegPerRad, st.speed, st.stopped ? "  [stopped]" : "",
      st.accepts_input ? "" : "  [priority block: input refused]");
  if (st.movement)
    out += fmt::format("movement: {} #{} ({})\n", st.movement->name, st.movement->site,
                       st.movement->state);
  else
    out += "movement: none\n";
  out += fmt::format("queued movements: {}\n", st.queued);
  out += fmt::format("active commands: {}", st.commands.size());
  for (const CommandInfo& c : st.commands)
    out += fmt::format("\n  {} #{}{} {}", c.name, c.site, c.var.empty() ? "" : " -> " + c.var,
                       c.state);
  out += "\nvariables:";
  if (st.variables.empty()) out += " none";
  for (const VariableInfo& v : st.variables)
    out += fmt::format("\n  {} status={} ok={} value={:.3g} x={:.2f} y={:.2f} dist={:.2f}", v.name,
                       v.status, v.ok, v.value, v.x, v.y, v.dist);
  out += "\n";
  if (!st.held.empty())
    out += fmt::format("held: {} line(s) wait for their end\n",
                       std::count(st.held.begin(), st.held.end(), '\n'));
  if (st.collisions > 0) out += fmt::format("collisions: {}\n", st.collisions);
  return out;
}

void Repl::OnEvent(const Event& e) {
  const double t = static_cast<double>(e.tick) * robot_.Dt();
  const std::string who =
      e.site == UINT32_MAX ? e.subject : fmt::format("{} #{}", e.subject, e.site);
  switch (e.kind) {
    case EventKind::CommandEnded:
      Print(fmt::format("[{:.2f} s] {} ended: {}", t, who, OutcomeName(e.outcome)));
      break;
    case EventKind::CommandNote:
      Print(fmt::format("[{:.2f} s] {}: {}", t, who, e.detail));
      break;
    case EventKind::RuntimeError:
      Print(fmt::format("[{:.2f} s] runtime error: {}", t, e.detail));
      break;
    case EventKind::Priority:
      Print(
          fmt::format("[{:.2f} s] priority block: every other block ended; input refused until "
                      "it completes",
                      t));
      break;
    default:
      break;
  }
}

}  // namespace ilmr::live
