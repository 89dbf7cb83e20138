// Record and replay of a simulated run (see replay.h).
#include "tools/run/replay.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <vector>

#include "frontend/lexer_directive.h"
#include "grammar/files.h"
#include "grammar/result.h"
#include "model/robot_model.h"
#include "simulator/faults.h"
#include "simulator/world.h"

namespace ilmr::tools {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr std::string_view kFormat = "ilmr-run-record";
constexpr int kVersion = 1;

uint64_t Fnv1a(std::string_view s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string Hex(uint64_t v) {
  return fmt::format("{:016x}", v);
}

std::vector<std::string> Lines(const std::string& path) {
  std::vector<std::string> out;
  std::ifstream in(path, std::ios::binary);
  for (std::string line; std::getline(in, line);) out.push_back(std::move(line));
  return out;
}

// An event line with its file path cut to the base name (the replay's
// inputs live in another folder), and the tick it happened in.
std::string NormalEvent(const std::string& line, uint64_t* tick) {
  Json j = Json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return line;
  if (j.contains("file") && j["file"].is_string())
    j["file"] = fs::path(j["file"].get<std::string>()).filename().string();
  if (tick != nullptr && j.contains("tick") && j["tick"].is_number_unsigned())
    *tick = j["tick"].get<uint64_t>();
  return j.dump();
}

// A private folder for the files a run writes or a replay reads back.
std::string TempDir() {
  std::string tmpl = (fs::temp_directory_path() / "ilmr-replay-XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr) return {};
  return tmpl;
}

bool IsBundledRobot(const std::string& name) {
  return BundledRobotText(name).has_value();
}
bool IsBundledWorld(const std::string& name) {
  return sim::BundledWorldText(name).has_value();
}

// A file the run reads, as {"path", "text"} (text is bytes as JSON
// strings: \u escapes for what is not UTF-8 would be lossy, so bytes are hex).
Result<Json> FileEntry(const std::string& path) {
  Result<std::string> text = ReadFile(path, 64u << 20);
  if (!text) return Error{fmt::format("`{}`: {}", path, text.error())};
  std::string hex;
  hex.reserve(text->size() * 2);
  for (unsigned char c : *text) hex += fmt::format("{:02x}", c);
  return Json{{"path", path}, {"bytes", hex}};
}

Result<std::string> Bytes(const Json& entry) {
  if (!entry.is_object() || !entry.contains("bytes") || !entry["bytes"].is_string())
    return Error{"a file entry has no bytes"};
  const std::string& hex = entry["bytes"].get_ref<const std::string&>();
  if (hex.size() % 2 != 0) return Error{"a file entry's bytes are not hex"};
  std::string out(hex.size() / 2, '\0');
  for (size_t i = 0; i < out.size(); ++i) {
    unsigned v = 0;
    if (std::sscanf(hex.c_str() + 2 * i, "%2x", &v) != 1)
      return Error{"a file entry's bytes are not hex"};
    out[i] = static_cast<char>(v);
  }
  return out;
}

// The robot and world the run will use: what RunTask resolves from the
// options and the task's `// robot:` and `// world:` comments.
std::string ResolvedRobot(const RunOptions& o, std::string_view task_text) {
  if (!o.robot.empty()) return o.robot;
  std::string c = LeadingDirective(task_text, "robot");
  return c.empty() ? std::string(kDefaultRobot) : c;
}
std::string ResolvedWorld(const RunOptions& o, std::string_view task_text) {
  if (!o.world.empty()) return o.world;
  std::string c = WorldComment(task_text);
  return c.empty() ? std::string(sim::kDefaultWorld) : c;
}

// The name of a bundled robot or world, else its file's entry.
Result<Json> NamedOrFile(const std::string& name, bool bundled) {
  if (bundled) return Json{{"name", name}};
  return FileEntry(name);
}

Result<Json> Inputs(const RunOptions& o) {
  Json j;
  auto task = FileEntry(o.task);
  if (!task) return Error{task.error()};
  j["task"] = *task;
  std::string text = *Bytes(*task);
  auto robot = NamedOrFile(ResolvedRobot(o, text), IsBundledRobot(ResolvedRobot(o, text)));
  if (!robot) return Error{robot.error()};
  j["robot"] = *robot;
  const std::string world = ResolvedWorld(o, text);
  if (world.find('.') != std::string::npos && fs::path(world).extension() == ".yaml")
    return Error{"a map_server world (.yaml) cannot be recorded yet"};
  auto w = NamedOrFile(world, IsBundledWorld(world));
  if (!w) return Error{w.error()};
  j["world"] = *w;
  Json skills = Json::array();
  for (const std::string& dir : o.skill_dirs) {
    Json files = Json::array();
    auto paths = FilesIn(dir);
    if (!paths) return Error{fmt::format("`{}`: {}", dir, paths.error())};
    for (const std::string& p : *paths) {
      auto f = FileEntry(p);
      if (!f) return Error{f.error()};
      files.push_back(*f);
    }
    skills.push_back(Json{{"dir", dir}, {"files", files}});
  }
  j["skills"] = skills;
  // The kept paths a run may follow (--paths, path_files.h) as they were
  // when it began; a folder not made yet holds none.
  if (const std::string folder = PathsFolder(o); !folder.empty()) {
    Json files = Json::array();
    std::error_code ec;
    if (fs::is_directory(folder, ec)) {
      auto paths = FilesIn(folder, ".path");
      if (!paths) return Error{fmt::format("`{}`: {}", folder, paths.error())};
      for (const std::string& p : *paths) {
        auto f = FileEntry(p);
        if (!f) return Error{f.error()};
        files.push_back(*f);
      }
    }
    j["paths"] = Json{{"dir", folder}, {"files", files}};
  }
  j["seed"] = o.seed;
  j["max_time"] = o.max_time;
  Json faults = Json::array();
  for (const sim::Fault& f : o.faults) faults.push_back(sim::FormatFault(f));
  j["faults"] = faults;
  return j;
}

// Trace and event hashes of a finished run.
Json Hashes(const std::string& trace, const std::string& events) {
  Json rows = Json::array(), evs = Json::array();
  for (const std::string& l : Lines(trace)) rows.push_back(Hex(Fnv1a(l)));
  for (const std::string& l : Lines(events)) evs.push_back(Hex(Fnv1a(NormalEvent(l, nullptr))));
  return Json{{"trace", rows}, {"events", evs}};
}

bool WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  return static_cast<bool>(out);
}

// The run with --trace and --events kept (in `tmp` when the user gave none).
RunSummary RunKept(RunOptions o, const std::string& tmp, std::string* trace, std::string* events,
                   std::ostream& err) {
  if (o.trace_csv.empty()) o.trace_csv = tmp + "/trace.csv";
  if (o.events_jsonl.empty()) o.events_jsonl = tmp + "/events.jsonl";
  *trace = o.trace_csv;
  *events = o.events_jsonl;
  return RunTask(o, err);
}

}  // namespace

RunSummary RecordTask(const RunOptions& opts, const std::string& path, std::ostream& err) {
  RunSummary fail;
  if (opts.robot_bus != "sim") {
    fail.error = "--record needs the simulator (not --robot-bus ros2)";
    return fail;
  }
  auto inputs = Inputs(opts);
  if (!inputs) {
    fail.error = fmt::format("cannot record: {}", inputs.error());
    return fail;
  }
  const std::string tmp = TempDir();
  if (tmp.empty()) {
    fail.error = "cannot record: no temporary folder";
    return fail;
  }
  std::string trace, events;
  RunSummary s = RunKept(opts, tmp, &trace, &events, err);
  if (s.loaded) {
    Json rec{{"format", kFormat}, {"version", kVersion}, {"inputs", *inputs}};
    rec["check"] = Hashes(trace, events);
    rec["report"] = Json::parse(FormatReportJson(s, opts), nullptr, false);
    errno = 0;
    if (!WriteText(path, rec.dump(1) + "\n") && s.output_error.empty())
      s.output_error = CannotWrite(path);
  }
  std::error_code ec;
  fs::remove_all(tmp, ec);
  return s;
}

namespace {

// A field of the record, type-checked before it is read (nlohmann's at()
// and get() throw on another type, and a record may hold anything): the
// error names the field by its path in the record and says what it holds.
struct Field {
  const Json* j = nullptr;
  std::string where;  // e.g. "inputs.seed"

  Field At(const char* key) const {
    Field f{nullptr, where + "." + key};
    if (j != nullptr && j->is_object()) {
      if (auto it = j->find(key); it != j->end()) f.j = &*it;
    }
    return f;
  }
  Field At(size_t i) const { return {&(*j)[i], fmt::format("{}[{}]", where, i)}; }
  Error Wrong(std::string_view want) const {
    if (j == nullptr) return Error{fmt::format("malformed record: `{}` is missing", where)};
    return Error{fmt::format("malformed record: `{}` is {}, not {}", where, Holds(), want)};
  }
  std::string Holds() const {
    if (j->is_string()) return fmt::format("the string {}", j->dump());
    if (j->is_number_float() || j->is_number_integer())
      return fmt::format("the number {}", j->dump());
    return fmt::format("{} {}", j->is_array() || j->is_object() ? "an" : "a", j->type_name());
  }
  Result<std::string> String() const {
    if (j == nullptr || !j->is_string()) return Wrong("a string");
    return j->get<std::string>();
  }
  Result<size_t> Array() const {
    if (j == nullptr || !j->is_array()) return Wrong("a list");
    return j->size();
  }
};

// Writes the record's inputs below `dir` and the options that run them;
// each written file's recorded path goes into shown_paths.
Result<RunOptions> Materialise(const Json& in, const std::string& dir) {
  RunOptions o;
  const Field inputs{&in, "inputs"};
  auto put = [&](const Field& entry, const std::string& sub) -> Result<std::string> {
    if (entry.j == nullptr || !entry.j->is_object()) return entry.Wrong("a file entry");
    auto bytes = Bytes(*entry.j);
    if (!bytes) return Error{fmt::format("`{}`: {}", entry.where, bytes.error())};
    std::string recorded = "file";
    if (const Field path = entry.At("path"); path.j != nullptr) {
      auto p = path.String();
      if (!p) return Error{p.error()};
      recorded = *p;
    }
    const std::string name = fs::path(recorded).filename().string();
    const fs::path p = fs::path(dir) / sub / (name.empty() ? "file" : name);
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
    if (!WriteText(p.string(), *bytes)) return Error{fmt::format("cannot write `{}`", p.string())};
    o.shown_paths.emplace_back(p.string(), recorded);
    return p.string();
  };
  auto named = [&](const Field& entry, const std::string& sub) -> Result<std::string> {
    if (const Field name = entry.At("name"); name.j != nullptr) return name.String();
    return put(entry, sub);
  };
  auto task = put(inputs.At("task"), "task");
  if (!task) return Error{task.error()};
  o.task = *task;
  auto robot = named(inputs.At("robot"), "robot");
  if (!robot) return Error{robot.error()};
  o.robot = *robot;
  auto world = named(inputs.At("world"), "world");
  if (!world) return Error{world.error()};
  o.world = *world;
  const Field skills = inputs.At("skills");
  auto dirs = skills.Array();
  if (!dirs) return Error{dirs.error()};
  for (size_t k = 0; k < *dirs; ++k) {
    const Field folder = skills.At(k);
    const std::string sub = fmt::format("skills{}", k);
    const Field files = folder.At("files");
    auto n = files.Array();
    if (!n) return Error{n.error()};
    for (size_t i = 0; i < *n; ++i) {
      auto p = put(files.At(i), sub);
      if (!p) return Error{p.error()};
    }
    o.skill_dirs.push_back((fs::path(dir) / sub).string());
    std::error_code ec;
    fs::create_directories(o.skill_dirs.back(), ec);
    if (auto d = folder.At("dir").String()) o.shown_paths.emplace_back(o.skill_dirs.back(), *d);
  }
  if (inputs.j != nullptr && inputs.j->contains("paths")) {
    const Field folder = inputs.At("paths");
    const Field files = folder.At("files");
    auto n = files.Array();
    if (!n) return Error{n.error()};
    for (size_t i = 0; i < *n; ++i) {
      auto p = put(files.At(i), "paths");
      if (!p) return Error{p.error()};
    }
    o.paths_dir = (fs::path(dir) / "paths").string();
    std::error_code ec;
    fs::create_directories(o.paths_dir, ec);
    if (auto d = folder.At("dir").String()) o.shown_paths.emplace_back(o.paths_dir, *d);
  }
  const Field seed = inputs.At("seed");
  if (seed.j == nullptr || !seed.j->is_number_unsigned()) return seed.Wrong("a whole number >= 0");
  o.seed = seed.j->get<uint64_t>();
  const Field max_time = inputs.At("max_time");
  if (max_time.j == nullptr || !max_time.j->is_number()) return max_time.Wrong("a number");
  o.max_time = max_time.j->get<double>();
  if (!(o.max_time > 0) || !std::isfinite(o.max_time))
    return Error{fmt::format("malformed record: `inputs.max_time` is {}, not a time > 0",
                             max_time.j->dump())};
  const Field faults = inputs.At("faults");
  auto nf = faults.Array();
  if (!nf) return Error{nf.error()};
  for (size_t i = 0; i < *nf; ++i) {
    auto spec = faults.At(i).String();
    if (!spec) return Error{spec.error()};
    auto fault = sim::ParseFault(*spec);
    if (!fault) return Error{fmt::format("fault `{}`: {}", *spec, fault.error())};
    o.faults.push_back(*fault);
  }
  return o;
}

// The first recorded hash that the replay's lines do not give.
std::string FirstDifference(const Json& want, const std::vector<std::string>& lines,
                            std::string_view what, bool events) {
  if (!want.is_array()) return fmt::format("the record's {} check is not a list of hashes", what);
  const size_t n = std::min(want.size(), lines.size());
  for (size_t i = 0; i < n; ++i) {
    uint64_t tick = 0;
    const std::string line = events ? NormalEvent(lines[i], &tick) : lines[i];
    if (want[i].is_string() && want[i].get<std::string>() == Hex(Fnv1a(line))) continue;
    if (events)
      return fmt::format("{} {} (tick {}) differs: replayed `{}`", what, i + 1, tick, line);
    const std::string t = line.substr(0, line.find(','));
    return fmt::format("{} line {} (t = {} s) differs: replayed `{}`", what, i + 1, t, line);
  }
  if (want.size() != lines.size())
    return fmt::format("the {} has {} lines; the recording {}", what, lines.size(), want.size());
  return {};
}

}  // namespace

ReplayResult ReplayTask(const std::string& path, const RunOptions& outputs, std::ostream& err) {
  ReplayResult r;
  Result<std::string> text = ReadFile(path, 1u << 30);
  if (!text) {
    r.error = text.error();
    return r;
  }
  Json rec = Json::parse(*text, nullptr, /*allow_exceptions=*/false);
  // Each field's type is checked before it is read: value() and get() throw
  // on another type, and a record file may hold anything.
  const auto format = rec.is_object() ? rec.find("format") : rec.end();
  if (format == rec.end() || !format->is_string() || format->get<std::string>() != kFormat) {
    r.error = fmt::format("not an ilmr-run record (format \"{}\")", kFormat);
    return r;
  }
  const auto version = rec.find("version");
  if (version == rec.end() || !version->is_number_integer() ||
      version->get<int64_t>() != kVersion) {
    r.error = fmt::format("record version {} (this ilmr-run reads {})",
                          version == rec.end() ? "missing" : version->dump(), kVersion);
    return r;
  }
  const std::string tmp = TempDir();
  if (tmp.empty()) {
    r.error = "no temporary folder";
    return r;
  }
  auto opts = rec.contains("inputs") ? Materialise(rec["inputs"], tmp)
                                     : Result<RunOptions>(Error{"the record has no inputs"});
  if (!opts) {
    r.error = opts.error();
    std::error_code ec;
    fs::remove_all(tmp, ec);
    return r;
  }
  opts->trace_csv = outputs.trace_csv;
  opts->events_jsonl = outputs.events_jsonl;
  opts->plot_svg = outputs.plot_svg;
  opts->report_json = outputs.report_json;
  opts->progress = outputs.progress;
  std::string trace, events;
  r.summary = RunKept(*opts, tmp, &trace, &events, err);
  r.options = *opts;
  r.ok = r.summary.loaded;
  if (!r.ok) r.error = r.summary.error;
  if (r.ok) {
    const Json check =
        rec.contains("check") && rec["check"].is_object() ? rec["check"] : Json::object();
    const std::vector<std::string> rows = Lines(trace), evs = Lines(events);
    r.trace_rows = rows.size();
    r.events = evs.size();
    const Json no = Json::array();
    r.difference = FirstDifference(check.value("trace", no), rows, "trace", false);
    if (r.difference.empty())
      r.difference = FirstDifference(check.value("events", no), evs, "event", true);
    r.identical = r.difference.empty();
  }
  std::error_code ec;
  fs::remove_all(tmp, ec);
  return r;
}

}  // namespace ilmr::tools
