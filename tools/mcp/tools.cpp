// ilmr-mcp's tools (server.h): each with its input and output schema and
// the code it runs. check_task runs the compile pipeline's check
// (bytecode/compile.h), simulate_task the run session of `ilmr-run`
// (tools/run/run_session.h), the session tools LiveSessions (live.h).
#include <fmt/format.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "bytecode/compile.h"
#include "frontend/lexer_directive.h"
#include "grammar/diagnostic_help.h"
#include "grammar/limits.h"
#include "model/robot_model.h"
#include "simulator/world.h"
#include "tools/ilmrc_driver.h"
#include "tools/live/live_session.h"
#include "tools/mcp/limits.h"
#include "tools/mcp/server.h"
#include "tools/run/run_session.h"

namespace ilmr::mcp {
namespace {

// A schema's `enum` from a vocabulary's table of names (grammar/enum_names.h).
json NamesJson(std::span<const std::string_view> names) {
  json out = json::array();
  for (std::string_view n : names) out.push_back(std::string(n));
  return out;
}

std::vector<std::string> Names(const std::vector<std::string_view>& v) {
  return {v.begin(), v.end()};
}

json RobotParam() {
  return {{"type", "string"},
          {"enum", Names(BundledRobotNames())},
          {"description",
           "bundled robot model (ilmr://robots/NAME); default: the task's `// robot:` comment "
           "when it names one, else moro"}};
}
json WorldParam() {
  return {{"type", "string"},
          {"enum", Names(sim::BundledWorldNames())},
          {"description",
           "bundled world (ilmr://worlds/NAME); default: the task's `// world:` comment when it "
           "names one, else open"}};
}
json TaskText(const std::string& what) {
  return {{"type", "string"}, {"maxLength", limits::kMaxMcpTaskBytes}, {"description", what}};
}
json SessionParam() {
  return {{"type", "string"}, {"description", "the session id start_session gave"}};
}
json Object(json properties, std::vector<std::string> required = {}) {
  return {{"type", "object"},
          {"properties", std::move(properties)},
          {"required", required},
          {"additionalProperties", false}};
}
// Output objects: their fields are listed, others may follow.
json Out(json properties, std::vector<std::string> required) {
  return {{"type", "object"}, {"properties", std::move(properties)}, {"required", required}};
}

json PositionSchema() {
  return {{"type", "object"},
          {"properties",
           {{"line", {{"type", "integer"}}},
            {"col", {{"type", "integer"}}},
            {"end_line", {{"type", "integer"}}},
            {"end_col", {{"type", "integer"}}}}}};
}

json DiagnosticSchema() {
  json fixit = PositionSchema();
  fixit["properties"]["replacement"] = {{"type", "string"}};
  fixit["properties"]["fixed_line"] = {{"type", "string"},
                                       {"description", "the line with the replacement applied"}};
  return {
      {"type", "object"},
      {"required", {"id", "severity", "message", "text"}},
      {"properties",
       {{"id",
         {{"type", "string"}, {"description", "registry id; explain_diagnostic explains it"}}},
        {"severity", {{"type", "string"}, {"enum", NamesJson(kSeverityNames)}}},
        {"file", {{"type", "string"}}},
        {"line", {{"type", "integer"}}},
        {"col", {{"type", "integer"}}},
        {"end_line", {{"type", "integer"}}},
        {"end_col", {{"type", "integer"}}},
        {"message", {{"type", "string"}}},
        {"text", {{"type", "string"}, {"description", "file:line:col: severity: message [Id]"}}},
        {"notes", {{"type", "array"}, {"items", {{"type", "object"}}}}},
        {"fixit", fixit}}}};
}

// The events and notes every live-session answer carries.
json SessionOut(json properties, std::vector<std::string> required) {
  properties["session"] = {{"type", "string"}};
  properties["time"] = {{"type", "number"}, {"description", "s of robot time"}};
  properties["events"] = {
      {"type", "array"},
      {"items", {{"type", "object"}}},
      {"description",
       "VM events since the previous call on this session (docs/LIVE.md: tick, event, line, "
       "col, command, subject, var, outcome, value, detail)"}};
  properties["events_dropped"] = {{"type", "integer"}};
  properties["notes"] = {{"type", "array"}, {"items", {{"type", "string"}}}};
  required.insert(required.end(), {"session", "events"});
  return Out(std::move(properties), std::move(required));
}

// The robot or world to use: the argument, else the task's comment when it
// names a bundled one, else the default. Files are never read: an agent
// reaches only the bundled models and worlds.
std::string Choose(const json& args, const char* key, std::string_view text,
                   const std::vector<std::string_view>& bundled, std::string_view fallback,
                   std::vector<std::string>& notes) {
  if (args.contains(key)) return args[key];
  std::string comment = LeadingDirective(text, key);
  if (comment.empty()) return std::string(fallback);
  if (std::find(bundled.begin(), bundled.end(), comment) != bundled.end()) return comment;
  notes.push_back(
      fmt::format("the task's `// {}: {}` is not a bundled {}; using {} (ilmr-mcp "
                  "reads no files)",
                  key, comment, key, fallback));
  return std::string(fallback);
}

json DiagnosticToJson(const SourceManager& sm, const Diagnostic& d) {
  json j{{"id", std::string(Info(d.id).name)},
         {"severity", std::string(SeverityName(d.severity))},
         {"message", d.message},
         {"text", FormatText(sm, d)}};
  if (d.range.Valid()) {
    const LineCol b = sm.Begin(d.range), e = sm.End(d.range);
    j["file"] = sm.File(d.range.file).Name();
    j["line"] = b.line;
    j["col"] = b.col;
    j["end_line"] = e.line;
    j["end_col"] = e.col;
  }
  json notes = json::array();
  for (const Diagnostic::Note& n : d.notes) {
    json nj{{"message", n.message}};
    if (n.range.Valid()) {
      nj["line"] = sm.Begin(n.range).line;
      nj["col"] = sm.Begin(n.range).col;
    }
    notes.push_back(std::move(nj));
  }
  j["notes"] = notes;
  if (d.fixit && d.fixit->range.Valid()) {
    const SourceFile& f = sm.File(d.fixit->range.file);
    const LineCol b = sm.Begin(d.fixit->range), e = sm.End(d.fixit->range);
    json fj{{"line", b.line},
            {"col", b.col},
            {"end_line", e.line},
            {"end_col", e.col},
            {"replacement", d.fixit->replacement}};
    if (b.line == e.line) {
      std::string line(f.LineText(b.line));
      if (b.col >= 1 && e.col >= b.col && e.col - 1 <= line.size())
        fj["fixed_line"] =
            line.substr(0, b.col - 1) + d.fixit->replacement + line.substr(e.col - 1);
    }
    j["fixit"] = fj;
  }
  return j;
}

// ---- check_task ------------------------------------------------------------

// A result that is its structured content alone (the text is that, as JSON).
ToolResult Structured(json structured) {
  return {std::move(structured), {}, {}};
}

ToolResult CheckTask(const json& args) {
  const std::string text = args["text"];
  std::vector<std::string> notes;
  const std::string robot = Choose(args, "robot", text, BundledRobotNames(), kDefaultRobot, notes);
  SourceManager sm;
  DiagnosticEngine diags;
  const FileId file = sm.Add("task.ilmr", text);
  tools::DriverOptions dopts;
  dopts.robot = robot;
  CompileOptions options = tools::PipelineOptions(dopts, Stage::Check);
  auto task = CompileTask(file, options, sm, diags);
  json list = json::array();
  for (const Diagnostic& d : diags.All()) list.push_back(DiagnosticToJson(sm, d));
  const bool ok = !diags.HasErrors() && task->failure == CompiledTask::Failure::None;
  json out{{"ok", ok},
           {"robot", robot},
           {"errors", diags.ErrorCount()},
           {"warnings", diags.WarningCount()},
           {"diagnostics", list},
           {"notes", notes}};
  std::string summary = ok ? fmt::format("the task checks for {}: no errors, {} warning(s)", robot,
                                         diags.WarningCount())
                           : fmt::format("{} error(s), {} warning(s) for {}", diags.ErrorCount(),
                                         diags.WarningCount(), robot);
  for (const Diagnostic& d : diags.All()) summary += "\n" + FormatText(sm, d);
  return {out, {}, summary};
}

// ---- explain_diagnostic ---------------------------------------------------

ToolResult Explain(const json& args) {
  const std::string id = args["id"];
  auto found = DiagIdFromName(id);
  if (!found) {
    // The closest id by edit distance (ids are long: DidYouMean's cut-off
    // is for short words).
    std::string_view best;
    size_t best_d = SIZE_MAX;
    for (size_t i = 0; i < static_cast<size_t>(DiagId::kCount); ++i) {
      std::string_view n = Info(static_cast<DiagId>(i)).name;
      size_t d = EditDistance(id, n);
      if (d < best_d) best_d = d, best = n;
    }
    throw ToolError{fmt::format("no diagnostic `{}`{}", id,
                                best_d <= 3 ? fmt::format("; did you mean `{}`?", best) : "")};
  }
  const DiagInfo& info = Info(*found);
  auto help = HelpFor(*found);
  json out{{"id", std::string(info.name)},
           {"severity", std::string(SeverityName(info.severity))},
           {"phase", std::string(PhaseOf(*found))},
           {"message_template", std::string(info.tmpl)},
           {"meaning", help ? std::string(help->meaning)
                            : fmt::format("a {} diagnostic: {}", PhaseOf(*found), info.tmpl)},
           {"how_to_fix",
            help ? std::string(help->fix) : std::string("read the message: it names the rule")},
           {"docs", "ilmr://language (docs/LANGUAGE.md)"}};
  std::string text =
      fmt::format("{} ({} {}): {}\nHow to fix: {}", out["id"].get<std::string>(),
                  out["phase"].get<std::string>(), out["severity"].get<std::string>(),
                  out["meaning"].get<std::string>(), out["how_to_fix"].get<std::string>());
  return {out, {}, text};
}

// ---- simulate_task ---------------------------------------------------------

// A private folder for one run's files, removed afterwards.
struct TempDir {
  std::string path;
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "ilmr-mcp-XXXXXX").string();
    if (mkdtemp(tmpl.data()) != nullptr) path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path.empty()) std::filesystem::remove_all(path, ec);
  }
};

void Replace(std::string& s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
}

ToolResult Simulate(const json& args) {
  const std::string text = args["text"];
  std::vector<std::string> notes;
  tools::RunOptions opts;
  opts.robot = Choose(args, "robot", text, BundledRobotNames(), kDefaultRobot, notes);
  opts.world = Choose(args, "world", text, sim::BundledWorldNames(), sim::kDefaultWorld, notes);
  opts.seed = args.value("seed", uint64_t{1});
  opts.max_time = args.value("max_time", 600.0);
  TempDir dir;
  if (dir.path.empty()) throw ToolError{"cannot make a temporary folder for the run"};
  opts.task = dir.path + "/task.ilmr";
  opts.plot_svg = dir.path + "/plot.svg";
  {
    FILE* f = fopen(opts.task.c_str(), "wb");
    if (f == nullptr || fwrite(text.data(), 1, text.size(), f) != text.size()) {
      if (f) fclose(f);
      throw ToolError{"cannot write the task to a temporary file"};
    }
    fclose(f);
  }
  std::ostringstream err;
  tools::RunSummary s = tools::RunTask(opts, err);
  std::string log = err.str();
  Replace(log, opts.task, "task.ilmr");
  std::vector<std::string> lines;
  for (std::istringstream in(log); std::getline(in, log);)
    if (!log.empty()) lines.push_back(log);
  if (!s.loaded && !s.error.empty() && s.sim_time == 0 && !s.completed) {
    // Not run: the task failed the checker (or its robot or world).
    json out{{"outcome", "rejected"}, {"completed", false},  {"stalled", false},
             {"why", s.error},        {"robot", opts.robot}, {"world", opts.world},
             {"seed", opts.seed},     {"log", lines},        {"notes", notes}};
    std::string t = "not run: " + s.error;
    for (const std::string& l : lines) t += "\n" + l;
    return {out, {}, t};
  }
  json report = json::parse(tools::FormatReportJson(s, opts), nullptr, false);
  if (report.is_object()) report["task"] = "task.ilmr";
  const bool time_limit = !s.completed && s.sim_time >= opts.max_time - 1e-9;
  std::string outcome = s.completed  ? "completed"
                        : s.stalled  ? "stalled"
                        : time_limit ? "time_limit"
                                     : "failed";
  json out{{"outcome", outcome},   {"completed", s.completed},
           {"stalled", s.stalled}, {"why", s.why},
           {"robot", s.robot},     {"world", s.world},
           {"seed", opts.seed},    {"max_time", opts.max_time},
           {"report", report},     {"summary", tools::FormatSummary(s)},
           {"log", lines},         {"notes", notes}};
  std::vector<json> extra;
  auto svg = ReadFile(opts.plot_svg);
  if (svg) {
    Replace(*svg, opts.task, "task.ilmr");  // the title names the task, not the temp file
    out["plot"] = {{"mimeType", "image/svg+xml"}, {"bytes", svg->size()}};
    extra.push_back({{"type", "image"}, {"data", Base64(*svg)}, {"mimeType", "image/svg+xml"}});
  }
  return {out, extra, outcome + ": " + tools::FormatSummary(s)};
}

}  // namespace

std::vector<Tool> MakeTools(Server& server) {
  std::vector<Tool> tools;
  const json read_only{
      {"readOnlyHint", true}, {"destructiveHint", false}, {"openWorldHint", false}};
  const json drives{{"readOnlyHint", false}, {"destructiveHint", false}, {"openWorldHint", true}};

  tools.push_back(
      {"check_task", "Check an ILMR task",
       "Checks an ILMR task against a robot model with the compiler's static checker (what "
       "`ilmrc check` runs): syntax, commands and their arguments, the robot's ranges (speed, "
       "curvature, actuators), variables and waits. Returns every diagnostic with its id, range, "
       "message and fix-it. Nothing runs.",
       Object({{"text", TaskText("the task text (ILMR source, one statement per line)")},
               {"robot", RobotParam()}},
              {"text"}),
       Out({{"ok", {{"type", "boolean"}, {"description", "no errors"}}},
            {"robot", {{"type", "string"}}},
            {"errors", {{"type", "integer"}}},
            {"warnings", {{"type", "integer"}}},
            {"diagnostics", {{"type", "array"}, {"items", DiagnosticSchema()}}},
            {"notes", {{"type", "array"}, {"items", {{"type", "string"}}}}}},
           {"ok", "robot", "errors", "warnings", "diagnostics"}),
       read_only, [](Connection&, const json& a) { return CheckTask(a); }});

  tools.push_back(
      {"explain_diagnostic", "Explain a diagnostic id",
       "What a diagnostic id (the `[Id]` at the end of a message, e.g. CheckSpeedAboveMax) "
       "means and how to fix it, from the diagnostic registry.",
       Object(
           {{"id", {{"type", "string"}, {"maxLength", 64}, {"description", "e.g. CheckArgCount"}}}},
           {"id"}),
       Out({{"id", {{"type", "string"}}},
            {"severity", {{"type", "string"}}},
            {"phase", {{"type", "string"}}},
            {"message_template", {{"type", "string"}}},
            {"meaning", {{"type", "string"}}},
            {"how_to_fix", {{"type", "string"}}},
            {"docs", {{"type", "string"}}}},
           {"id", "severity", "phase", "message_template", "meaning", "how_to_fix"}),
       read_only, [](Connection&, const json& a) { return Explain(a); }});

  tools.push_back(
      {"simulate_task", "Simulate an ILMR task",
       "Runs a task in the simulator exactly as `ilmr-run` does (checked, lowered, on the VM, "
       "the runtime and the simulated robot; virtual time, deterministic for a seed) and "
       "returns the outcome (completed, stalled, failed, time_limit, or rejected by the "
       "checker), why, the run report's figures and the plot of the run as an SVG image.",
       Object({{"text", TaskText("the task text")},
               {"robot", RobotParam()},
               {"world", WorldParam()},
               {"seed", {{"type", "integer"}, {"minimum", 0}, {"description", "default 1"}}},
               {"max_time",
                {{"type", "number"},
                 {"minimum", 0.01},
                 {"maximum", limits::kMaxMcpSimTime},
                 {"description",
                  fmt::format("s of virtual time before the run is stopped; default 600, at most "
                              "{} (limits::kMaxMcpSimTime)",
                              limits::kMaxMcpSimTime)}}}},
              {"text"}),
       Out({{"outcome",
             {{"type", "string"},
              {"enum", {"completed", "stalled", "failed", "time_limit", "rejected"}}}},
            {"completed", {{"type", "boolean"}}},
            {"stalled", {{"type", "boolean"}}},
            {"why", {{"type", "string"}}},
            {"robot", {{"type", "string"}}},
            {"world", {{"type", "string"}}},
            {"seed", {{"type", "integer"}}},
            {"max_time", {{"type", "number"}}},
            {"report", {{"type", "object"}, {"description", "ilmr-run --report's JSON"}}},
            {"summary", {{"type", "string"}}},
            {"log", {{"type", "array"}, {"items", {{"type", "string"}}}}},
            {"plot", {{"type", "object"}}},
            {"notes", {{"type", "array"}, {"items", {{"type", "string"}}}}}},
           {"outcome", "completed", "why"}),
       read_only, [](Connection&, const json& a) { return Simulate(a); }});

  LiveSessions& live = server.Live();
  tools.push_back(
      {"start_session", "Start a live robot session",
       "Starts a live session: the simulated robot (default), or the robot an `ilmr-run "
       "--listen` is attached to (`attach`). A `task` given here is checked first and refused "
       "with its diagnostics when it fails; then it starts at once. The robot then runs in real "
       "time; feed adds lines. With no call for the silence timeout the robot is brought to a "
       "controlled stop; when the client disconnects it stops and the session ends.",
       Object({{"robot", RobotParam()},
               {"world", WorldParam()},
               {"seed", {{"type", "integer"}, {"minimum", 0}}},
               {"task", TaskText("a whole task to start with (optional)")},
               {"attach",
                {{"type", "string"},
                 {"maxLength", 256},
                 {"description",
                  "sim (default), or an `ilmr-run --listen` address on this machine: unix:PATH "
                  "or tcp:127.0.0.1:PORT"}}},
               {"token_file",
                {{"type", "string"},
                 {"maxLength", 4096},
                 {"description", "tcp: the token file ilmr-run wrote (--token-file)"}}}}),
       SessionOut({{"robot", {{"type", "string"}}},
                   {"world", {{"type", "string"}}},
                   {"describe", {{"type", "string"}}},
                   {"silence_timeout", {{"type", "number"}}},
                   {"max_session_time", {{"type", "number"}}},
                   {"task", {{"type", "object"}}}},
                  {"describe"}),
       drives, [&live](Connection& c, const json& a) {
         StartRequest r;
         r.robot = a.value("robot", std::string(kDefaultRobot));
         r.world = a.value("world", std::string(sim::kDefaultWorld));
         r.seed = a.value("seed", uint64_t{1});
         r.task = a.value("task", "");
         r.attach = a.value("attach", "");
         r.token_file = a.value("token_file", "");
         if (!a.contains("robot") || !a.contains("world")) {
           std::vector<std::string> notes;
           r.robot = Choose(a, "robot", r.task, BundledRobotNames(), kDefaultRobot, notes);
           r.world =
               Choose(a, "world", r.task, sim::BundledWorldNames(), sim::kDefaultWorld, notes);
         }
         return Structured(live.Start(c.id, r));
       }});

  const json line_result{{"status", {{"type", "string"}, {"enum", NamesJson(kLineStatusNames)}}},
                         {"message", {{"type", "string"}}},
                         {"diagnostics", {{"type", "array"}, {"items", {{"type", "object"}}}}},
                         {"commands", {{"type", "array"}, {"items", {{"type", "object"}}}}}};
  tools.push_back(
      {"feed", "Feed lines to a live session",
       "Feeds one line (or several, or a whole task) to a live session, exactly as typed in "
       "`ilmr-run --live`: each line is checked before it runs (rejected lines come back with "
       "their diagnostics and do nothing), joins the current block and starts on the next tick; "
       "an empty line starts a new concurrent block; an open if/while/check is held until it is "
       "closed. `text` is a whole task checked as one.",
       Object({{"session", SessionParam()},
               {"line", {{"type", "string"}, {"maxLength", limits::kMaxLineBytes}}},
               {"lines",
                {{"type", "array"},
                 {"maxItems", 1000},
                 {"items", {{"type", "string"}, {"maxLength", limits::kMaxLineBytes}}}}},
               {"text", TaskText("a whole task, checked as one unit")}},
              {"session"}),
       SessionOut({{"results", {{"type", "array"}, {"items", Out(line_result, {"status"})}}}},
                  {"results"}),
       drives, [&live](Connection& c, const json& a) {
         const std::string id = a["session"];
         int given = a.contains("line") + a.contains("lines") + a.contains("text");
         if (given != 1) throw ToolError{"give exactly one of `line`, `lines` or `text`"};
         std::vector<std::string> lines;
         if (a.contains("line")) lines.push_back(a["line"]);
         if (a.contains("lines"))
           for (const json& l : a["lines"]) lines.push_back(l);
         for (const std::string& l : lines)
           if (l.find('\n') != std::string::npos)
             throw ToolError{"a line may not hold `\\n`; give several in `lines`, or `text`"};
         json results = json::array();
         json last;
         if (a.contains("text")) {
           last = live.Load(c.id, id, a["text"]);
           results.push_back({{"status", last["status"]},
                              {"message", last["message"]},
                              {"diagnostics", last["diagnostics"]},
                              {"commands", last["commands"]}});
         }
         json events = json::array(), notes = json::array();
         size_t dropped = 0;
         for (const std::string& l : lines) {
           last = live.Feed(c.id, id, l);
           for (json& e : last["events"]) events.push_back(std::move(e));
           for (json& n : last["notes"]) notes.push_back(std::move(n));
           dropped += last.value("events_dropped", size_t{0});
           results.push_back({{"status", last["status"]},
                              {"message", last["message"]},
                              {"diagnostics", last["diagnostics"]},
                              {"commands", last["commands"]}});
         }
         if (!a.contains("text")) {
           last["events"] = events;
           last["notes"] = notes;
           last["events_dropped"] = dropped;
         }
         json out{{"session", id},
                  {"time", last["time"]},
                  {"results", results},
                  {"events", last["events"]},
                  {"events_dropped", last["events_dropped"]},
                  {"notes", last["notes"]}};
         return Structured(out);
       }});

  tools.push_back(
      {"status", "Status of a live session",
       "The robot's pose and speed (world frame), whether it is stopped, the movement holding "
       "the lock and the queue, every running command, the variables, held lines, collisions; "
       "and the events since the last call.",
       Object({{"session", SessionParam()}}, {"session"}),
       SessionOut({{"status", {{"type", "object"}}}}, {"status"}), read_only,
       [&live](Connection& c, const json& a) {
         return Structured(live.Status(c.id, a["session"]));
       }});

  const json control_out{{"done", {{"type", "boolean"}}}, {"why", {{"type", "string"}}}};
  // The controls that take only the session, one row each.
  struct Control {
    const char* name;
    const char* title;
    const char* description;
  };
  for (const Control& k : {
           Control{"stop", "Stop the robot (controlled)",
                   "Suspends every movement: the robot decelerates to a standstill; `cont` "
                   "resumes. Refused while a `priority = highest` block runs."},
           Control{"cont", "Continue after stop",
                   "Resumes the movements `stop` suspended (also after a silence stop)."},
           Control{"reset", "Reset a protective stop",
                   "Lifts a latched protective stop (the emergency stop, a drive or odometry "
                   "fault), which halted every task. Refused while the e-stop is still pressed. "
                   "Nothing resumes: feed or load what should run next."},
       }) {
    const std::string verb = k.name;
    tools.push_back(
        {k.name, k.title, k.description, Object({{"session", SessionParam()}}, {"session"}),
         SessionOut(control_out, {"done"}), drives, [&live, verb](Connection& c, const json& a) {
           return Structured(live.Control(c.id, a["session"], verb, ""));
         }});
  }
  tools.push_back(
      {"break", "Break commands",
       "Ends the commands that match `name` (a command name, a bound variable), or every "
       "command when `name` is left out, as `break(name)` / `break` in a task.",
       Object({{"session", SessionParam()}, {"name", {{"type", "string"}, {"maxLength", 256}}}},
              {"session"}),
       SessionOut(control_out, {"done"}), drives, [&live](Connection& c, const json& a) {
         return Structured(live.Control(c.id, a["session"], "break", a.value("name", "")));
       }});
  tools.push_back(
      {"end_session", "End a live session",
       "Brings the robot to a controlled stop, waits until it stands still and ends the "
       "session; returns the final pose.",
       Object({{"session", SessionParam()}}, {"session"}),
       SessionOut({{"ended", {{"type", "string"}}},
                   {"at_rest", {{"type", "boolean"}}},
                   {"summary", {{"type", "string"}}},
                   {"status", {{"type", "object"}}}},
                  {"ended", "at_rest"}),
       drives,
       [&live](Connection& c, const json& a) { return Structured(live.End(c.id, a["session"])); }});
  return tools;
}

}  // namespace ilmr::mcp
