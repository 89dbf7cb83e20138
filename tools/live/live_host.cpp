// The live host loop (live_host.h).
#include "tools/live/live_host.h"

#include <fmt/format.h>
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <ostream>
#include <thread>
#include <vector>

#include "grammar/geometry.h"
#include "host/pacer.h"
#include "tools/live/repl.h"

namespace ilmr::live {
namespace {

using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_signal = 0;
void OnSignal(int sig) {
  g_signal = sig;
}

}  // namespace

int RunLive(const HostOptions& opts, std::ostream& err) {
  std::string error;
  std::unique_ptr<LiveRobot> robot = LiveRobot::Create(opts.robot, err, error);
  if (!robot) {
    err << "ilmr-run: " << error << '\n';
    return 2;
  }
  std::unique_ptr<PlannerLink> link;
  if (opts.link) {
    link = PlannerLink::Open(*opts.link, *robot, error);
    if (!link) {
      err << "ilmr-run: " << error << '\n';
      return 2;
    }
    err << "ilmr-run: " << link->Describe() << '\n' << std::flush;
  }
  const bool tty = isatty(0) != 0;
  std::unique_ptr<Repl> repl;
  if (opts.repl) {
    if (tty)
      fmt::print("ilmr-run --live: {} in {}. :help for help, :quit to stop and leave.\n",
                 robot->Session().Setup().model.name,
                 opts.robot.world.empty() ? "the world" : opts.robot.world);
    fflush(stdout);
    repl = std::make_unique<Repl>(*robot, tty);
  }
  g_signal = 0;
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGPIPE, SIG_IGN);

  bool stdin_open = opts.repl;
  uint64_t input_end_tick = 0;
  std::vector<pollfd> fds;
  // Each tick's start against its absolute deadline (host/pacer.h); the
  // planner link sees every tick as an observer of the robot's stack.
  host::Pacer pacer(robot->Dt());
  for (;;) {
    while (pacer.Due(Clock::now())) {
      pacer.Started();
      robot->Tick();
    }
    if (g_signal != 0) break;
    if (repl && repl->QuitRequested()) break;
    if (repl && repl->InputEnded() && stdin_open) {
      stdin_open = false;
      input_end_tick = robot->TickCount();
    }
    // Scripted input ended: once what it started has run (its commands
    // start on the next tick), leave, unless planners may still come.
    if (!stdin_open && repl && !link && robot->TickCount() > input_end_tick + 1 && robot->Idle())
      break;
    fds.clear();
    if (stdin_open) fds.push_back({0, POLLIN, 0});
    if (link) link->AddFds(fds);
    auto wait =
        std::chrono::duration_cast<std::chrono::nanoseconds>(pacer.Deadline() - Clock::now());
    timespec ts{0, 0};
    if (wait.count() > 0) {
      ts.tv_sec = static_cast<time_t>(wait.count() / 1000000000);
      ts.tv_nsec = static_cast<long>(wait.count() % 1000000000);
    }
    int n = ppoll(fds.data(), fds.size(), &ts, nullptr);
    if (n <= 0) continue;
    size_t at = 0;
    if (stdin_open) {
      if (fds[0].revents & (POLLIN | POLLHUP | POLLERR)) repl->OnReadable();
      at = 1;
    }
    if (link) link->Ready(fds.data(), fds.size());
    (void)at;
  }
  if (repl && tty) fputs("\n", stdout);
  robot->Session().Machine().OutsideStop();
  const host::RestResult stopped = robot->BringToRest(&pacer, opts.max_rest_wait);
  const bool rest = stopped.at_rest;
  StatusInfo st = robot->Status();
  std::string end =
      fmt::format("{} at ({:.2f}, {:.2f}, {:.1f}°) after {:.2f} s; {} collision{}",
                  rest ? "at rest" : "NOT at rest", st.pose.x, st.pose.y, st.pose.h * kDegPerRad,
                  st.time, st.collisions, st.collisions == 1 ? "" : "s");
  repl.reset();
  link.reset();
  const host::LatenessSummary l = pacer.Lateness().Summary();
  fmt::print(
      "realtime: {} ticks of {:.0f} µs; tick lateness p50 {:.0f} µs, p99 {:.0f} µs, max {:.0f} µs; "
      "{} overrun{} (ticks later than one period)\n",
      l.ticks, l.period_us, l.p50_us, l.p99_us, l.max_us, l.overruns, l.overruns == 1 ? "" : "s");
  fmt::print("{}\n", end);
  fflush(stdout);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  return rest && st.collisions == 0 ? 0 : 1;
}

}  // namespace ilmr::live
