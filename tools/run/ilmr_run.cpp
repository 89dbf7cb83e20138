// ilmr-run: run an ILMR task on the simulated robot, or on a ROS 2 robot.
//   ilmr-run [--robot NAME|FILE] [--world NAME|FILE] [--skills DIR].. [--seed N]
//            [--max-time S] [--realtime] [--trace out.csv] [--plot out.svg]
//            [--events out.jsonl] [--report out.json]
//            [--robot-bus sim|ros2] [--domain N] [--ros2 KEY=VALUE].. TASK
//   ilmr-run --live [--task FILE] [--listen ADDR] [--robot ..] [--world ..]
//   ilmr-run --listen unix:PATH|tcp:HOST:PORT [--task FILE] ...
// TASK is a source file (.ilmr) or a program image (.ilmrb). Exit status: 0
// the task completed, 1 it failed (collision, a failed command or runtime
// refusal, --max-time reached), 2 usage or input errors. With --live or
// --listen (tools/live, docs/LIVE.md) the robot runs paced to the wall clock
// and takes lines from the REPL or a planner until :quit or a signal; 0 it
// ended at rest.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>

#include "model/robot_model.h"
#include "simulator/faults.h"
#include "simulator/world.h"
#include "tools/cli_checks.h"
#include "tools/live/live_host.h"
#include "tools/run/replay.h"
#include "tools/run/run_session.h"

namespace {

constexpr int kExitCompleted = 0;
constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;

// --replay FILE: only the outputs may be given besides it.
int Replay(const CLI::App& app, const ilmr::tools::RunOptions& opts, const std::string& file,
           const std::string& record) {
  using namespace ilmr::tools;
  for (const char* o : {"--robot", "--world", "--skills", "--paths", "--seed", "--max-time",
                        "--fault", "--realtime", "--robot-bus", "TASK"}) {
    if (app.count(o) > 0 || !record.empty()) {
      fmt::print(stderr,
                 "ilmr-run: --replay takes the task and its options from the record; "
                 "give only --trace, --events, --plot, --report\n");
      return kExitUsage;
    }
  }
  ReplayResult r = ReplayTask(file, opts, std::cerr);
  if (!r.ok) {
    fmt::print(
        stderr, "ilmr-run: error: {} [CliBadReplay]\n",
        fmt::format(fmt::runtime(ilmr::Info(ilmr::DiagId::CliBadReplay).tmpl), file, r.error));
    return kExitUsage;
  }
  fmt::print("{}", FormatSummary(r.summary));
  if (!opts.report_json.empty() && r.summary.output_error.empty()) {
    errno = 0;
    std::ofstream out(opts.report_json);
    out << FormatReportJson(r.summary, r.options);
    out.close();
    if (!out) r.summary.output_error = CannotWrite(opts.report_json);
  }
  if (!r.summary.output_error.empty()) {
    fmt::print(stderr, "ilmr-run: error: {} [CliIo]\n", r.summary.output_error);
    return kExitUsage;
  }
  if (!r.identical) {
    fmt::print("replay: differs from the recording: {}\n", r.difference);
    return kExitFailed;
  }
  fmt::print("replay: identical to the recording ({} trace rows, {} events)\n", r.trace_rows,
             r.events);
  return kExitCompleted;
}

}  // namespace

namespace {

int Main(int argc, char** argv) {
  using namespace ilmr::tools;
  CLI::App app{
      "ilmr-run: run an ILMR task on the simulated robot (virtual time, deterministic for a "
      "seed).\n"
      "Exit status: 0 the task completed, 1 it failed (collision, a failed command or runtime "
      "refusal,\n"
      "--max-time reached), 2 usage or input errors."};
  app.set_version_flag("--version", "ilmr-run 0.1.0");
  RunOptions opts;
  app.add_option("--robot", opts.robot,
                 "robot model: " + ilmr::tools::NameList(ilmr::BundledRobotNames()) +
                     " or a ROBO.INI file; default: the task's `// robot: NAME` comment, else " +
                     std::string(ilmr::kDefaultRobot));
  app.add_option("--world", opts.world,
                 "world: " + ilmr::tools::NameList(ilmr::sim::BundledWorldNames()) +
                     ", a .world file or a ROS map_server map (.yaml); default: the task's "
                     "`// world: NAME` comment, else " +
                     std::string(ilmr::sim::kDefaultWorld));
  app.add_option("--skills", opts.skill_dirs,
                 "a folder of skill files to load after stdlib_skills/; repeatable")
      ->allow_extra_args(false);
  app.add_option("--paths", opts.paths_dir,
                 "folder where record(name) keeps a path as NAME.path and followpath(name) finds "
                 "one an earlier run kept (default: paths/ in the first --skills folder, else "
                 "none: a recorded path lasts for this run only)");
  app.add_option("--seed", opts.seed, "seed of the simulator's noise, 0…2^64-1 (default 1)")
      ->check(Unsigned64());
  app.add_option("--max-time", opts.max_time,
                 "give up after this many simulated seconds, finite, > 0 (default 600)")
      ->check(FiniteNumber(0, 1e9, /*open_lo=*/true));
  app.add_flag("--realtime", opts.realtime,
               "pace the simulation to the wall clock (absolute deadlines; the summary and "
               "--report give the ticks' lateness and overruns)");
  app.add_flag("--rt", opts.rt,
               "with --realtime, --live, --listen or --robot-bus ros2: ask for SCHED_FIFO and "
               "locked memory; says what was granted and what was not permitted");
  app.add_option("--trace", opts.trace_csv,
                 "write one CSV row per tick (t,x,y,h,v,curvature,ref_x,ref_y,...)");
  app.add_option("--plot", opts.plot_svg,
                 "write the world, reference paths and driven trajectory as SVG (a box the robot "
                 "took is a dashed outline)");
  app.add_option("--events", opts.events_jsonl, "write the VM's trace as JSON lines");
  app.add_option("--report", opts.report_json, "write the summary as JSON");
  app.add_option("--robot-bus", opts.robot_bus,
                 "sim: the in-process simulator (default); ros2: a ROS 2 robot over DDS (wall "
                 "clock; /odom, /scan in, /cmd_vel out; docs/ROS2.md)")
      ->check(CLI::IsMember({"sim", "ros2"}));
  std::optional<uint32_t> domain;
  app.add_option("--domain", domain,
                 "ROS 2 domain id with --robot-bus ros2 (default: ROS_DOMAIN_ID, else 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--ros2", opts.ros2_options,
                 "a ROS 2 bus option KEY=VALUE (topics, frames, QoS, cmd_vel_stamped, ...; "
                 "docs/ROS2.md); repeatable")
      ->allow_extra_args(false);
  std::vector<std::string> fault_specs;
  app.add_option(
         "--fault", fault_specs,
         "inject a fault into the simulated robot: " + std::string(ilmr::sim::kFaultSyntax) +
             " (seconds); repeatable; KIND: " + ilmr::sim::FaultKindsHelp() +
             " (docs/RELIABILITY.md has what each does)")
      ->allow_extra_args(false);
  std::string record, replay;
  app.add_option("--record", record,
                 "also write FILE (.ilmrlog): the task, robot, world, skills, seed, faults and a "
                 "hash of every trace row and event, for --replay");
  app.add_option("--replay", replay,
                 "run a --record FILE again and check that the trace and events are bit for bit "
                 "the recorded ones (exit 0), else say where they first differ (exit 1); "
                 "--trace/--events/--plot/--report may name outputs");
  app.add_option(
      "--journal", opts.journal,
      "keep FILE (JSON) saying what this run is doing, rewritten about once a second; "
      "a FILE an earlier run left unfinished (a crash, a power loss) is kept as "
      "FILE.crashed (older ones as FILE.crashed.1 … .4) and reported, and nothing of that run "
      "is resumed");
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "no progress line");
  bool live = false;
  std::string listen, live_task, token_file;
  bool keep_on_disconnect = false;
  app.add_flag("--live", live,
               "interactive: the robot runs paced to the wall clock while you type ILMR lines "
               "(a terminal: line editing, history, Tab completion; else lines from stdin)");
  app.add_option("--listen", listen,
                 "serve planners JSON-RPC 2.0, one message per line (docs/LIVE.md): "
                 "unix:PATH (owner-only socket) or tcp:HOST:PORT (a token is required)");
  app.add_option("--task", live_task,
                 "with --live/--listen: start with this task, then take input");
  app.add_option("--token-file", token_file,
                 "with --listen tcp:…: where to write the token (owner-only; default "
                 "$XDG_RUNTIME_DIR or $HOME /ilmr-run-PORT.token)");
  app.add_flag("--keep-on-disconnect", keep_on_disconnect,
               "with --listen: when the controlling client disconnects, keep going (default: a "
               "controlled stop)");
  double heartbeat = 0;
  app.add_option("--heartbeat", heartbeat,
                 "with --listen: the controlling client must send a message (any request, e.g. "
                 "`status`) at least every SECONDS, else a controlled stop and control is "
                 "released (default 0: no heartbeat)")
      ->check(FiniteNumber(0, 3600));
  app.add_option("TASK", opts.task, "task source (.ilmr) or program image (.ilmrb)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : kExitUsage;
  }
  if (domain) opts.ros2_options.push_back(fmt::format("domain={}", *domain));
  for (const std::string& spec : fault_specs) {
    auto f = ilmr::sim::ParseFault(spec);
    if (!f) {
      fmt::print(stderr, "ilmr-run: error: {} [CliBadFault]\n",
                 fmt::format(fmt::runtime(ilmr::Info(ilmr::DiagId::CliBadFault).tmpl), spec,
                             f.error(), ilmr::sim::kFaultSyntax, ilmr::sim::FaultNames()));
      return kExitUsage;
    }
    opts.faults.push_back(*f);
  }
  if (!opts.faults.empty() && opts.robot_bus != "sim") {
    fmt::print(stderr, "ilmr-run: --fault needs the simulator (not --robot-bus ros2)\n");
    return kExitUsage;
  }
  if (opts.robot_bus != "ros2" && !opts.ros2_options.empty()) {
    fmt::print(stderr, "ilmr-run: --domain and --ros2 need --robot-bus ros2\n");
    return kExitUsage;
  }
  std::string rt;
  if (opts.rt) {
    if (!opts.realtime && !live && listen.empty() && opts.robot_bus != "ros2") {
      fmt::print(stderr,
                 "ilmr-run: --rt needs a real-time loop: --realtime, --live, --listen or "
                 "--robot-bus ros2\n");
      return kExitUsage;
    }
    rt = ilmr::tools::RequestRealtime();
    fmt::print(stderr, "ilmr-run: --rt: {}\n", rt);
  }
  if (live || !listen.empty()) {
    if (opts.robot_bus != "sim") {
      fmt::print(
          stderr,
          "ilmr-run: --live and --listen run on the simulator only (not with --robot-bus ros2)\n");
      return kExitUsage;
    }
    if (!opts.task.empty()) {
      fmt::print(stderr, "ilmr-run: with --live or --listen give the task as --task FILE\n");
      return kExitUsage;
    }
    if (!opts.journal.empty()) {
      fmt::print(stderr, "ilmr-run: --journal is for a task run, not --live or --listen\n");
      return kExitUsage;
    }
    ilmr::live::HostOptions h;
    h.robot = {opts.robot, opts.world, opts.skill_dirs, true, opts.seed, live_task, opts.faults};
    h.repl = live;
    if (!listen.empty())
      h.link = ilmr::live::LinkOptions{listen, token_file, !keep_on_disconnect, heartbeat};
    return ilmr::live::RunLive(h, std::cerr);
  }
  if (!quiet)
    opts.progress =
        isatty(fileno(stderr)) ? RunOptions::Progress::InPlace : RunOptions::Progress::Lines;
  if (!replay.empty()) return Replay(app, opts, replay, record);
  if (opts.task.empty()) {
    fmt::print(stderr, "ilmr-run: a TASK is required (or --live / --listen); see --help\n");
    return kExitUsage;
  }

  RunSummary s = record.empty() ? RunTask(opts, std::cerr) : RecordTask(opts, record, std::cerr);
  s.rt = rt;
  if (!s.loaded) {
    fmt::print(stderr, "ilmr-run: {}\n", s.error);
    return kExitUsage;
  }
  fmt::print("{}", FormatSummary(s));
  // A failed write is an error naming the file (exit 2), never a silent
  // loss: the report is closed before it is checked (/dev/full fails there).
  std::string output_error = s.output_error;
  if (!opts.report_json.empty()) {
    errno = 0;
    std::ofstream out(opts.report_json);
    out << FormatReportJson(s, opts);
    out.close();
    if (!out && output_error.empty()) output_error = CannotWrite(opts.report_json);
  }
  if (!output_error.empty()) {
    fmt::print(stderr, "ilmr-run: error: {} [CliIo]\n", output_error);
    return kExitUsage;
  }
  if (!opts.plot_svg.empty()) fmt::print("plot: {}\n", opts.plot_svg);
  return s.completed ? kExitCompleted : kExitFailed;
}

}  // namespace

int main(int argc, char** argv) {
  return ilmr::tools::RunGuarded("ilmr-run", Main, argc, argv);
}
