// ilmr-run: run an ILMR task on the simulated robot.
//   ilmr-run [--robot NAME|FILE] [--world NAME|FILE] [--skills DIR].. [--seed N]
//            [--max-time S] [--realtime] [--trace out.csv] [--plot out.svg]
//            [--events out.jsonl] [--report out.json] TASK
// TASK is a source file (.ilmr) or a program image (.ilmrb). Exit status: 0
// the task completed, 1 it failed (collision, a failed command or runtime
// refusal, --max-time reached), 2 usage or input errors.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "tools/cli_checks.h"
#include "tools/run/run_session.h"

namespace {

constexpr int kExitCompleted = 0;
constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;

}  // namespace

int main(int argc, char** argv) {
  using namespace ilmr::tools;
  CLI::App app{
      "ilmr-run: run an ILMR task on the simulated robot (virtual time, deterministic for a "
      "seed).\n"
      "Exit status: 0 the task completed, 1 it failed (collision, a failed command or runtime "
      "refusal,\n"
      "--max-time reached), 2 usage or input errors."};
  app.set_version_flag("--version", "ilmr-run 0.1.0");
  RunOptions opts;
  app.add_option(
      "--robot", opts.robot,
      "robot model: moro, workpartner, diffdrive or a ROBO.INI file; default: the task's "
      "`// robot: NAME` comment, else moro");
  app.add_option("--world", opts.world,
                 "world: open, office, yard or a .world file; default: the task's `// world: NAME` "
                 "comment, else open");
  app.add_option("--skills", opts.skill_dirs,
                 "a folder of skill files to load after stdlib_skills/; repeatable")
      ->allow_extra_args(false);
  app.add_option("--seed", opts.seed, "seed of the simulator's noise, 0…2^64-1 (default 1)")
      ->check(Unsigned64());
  app.add_option("--max-time", opts.max_time,
                 "give up after this many simulated seconds, finite, > 0 (default 600)")
      ->check(FiniteNumber(0, 1e9, /*open_lo=*/true));
  app.add_flag("--realtime", opts.realtime, "pace the simulation to the wall clock");
  app.add_option("--trace", opts.trace_csv,
                 "write one CSV row per tick (t,x,y,h,v,curvature,ref_x,ref_y,...)");
  app.add_option("--plot", opts.plot_svg,
                 "write the world, reference paths and driven trajectory as SVG");
  app.add_option("--events", opts.events_jsonl, "write the VM's trace as JSON lines");
  app.add_option("--report", opts.report_json, "write the summary as JSON");
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "no progress line");
  app.add_option("TASK", opts.task, "task source (.ilmr) or program image (.ilmrb)")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : kExitUsage;
  }
  if (!quiet)
    opts.progress =
        isatty(fileno(stderr)) ? RunOptions::Progress::InPlace : RunOptions::Progress::Lines;

  RunSummary s = RunTask(opts, std::cerr);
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
