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
#include "simulator/pacer.h"
#include "tools/live/repl.h"

namespace ilmr::live {
namespace {

using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_signal = 0;
void OnSignal(int sig) {
  g_signal = sig;
}

// Runs `robot` to rest after a controlled stop, paced like the main loop.
bool BringToRest(LiveRobot& robot, PlannerLink* link, double max_wait) {
  robot.Session().Machine().OutsideStop();
  const double deadline = robot.Now() + max_wait;
  auto next = Clock::now();
  const auto dt =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(robot.Dt()));
  while (!robot.AtRest() && robot.Now() < deadline) {
    robot.Tick();
    if (link) link->AfterTick();
    next += dt;
    std::this_thread::sleep_until(next);
  }
  // One more tick so the final pose is reported at rest.
  robot.Tick();
  return robot.AtRest();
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

  const auto dt =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(robot->Dt()));
  auto next = Clock::now() + dt;
  bool stdin_open = opts.repl;
  uint64_t input_end_tick = 0;
  std::vector<pollfd> fds;
  // Each tick's start against its absolute deadline (simulator/pacer.h).
  sim::LatenessRecorder lateness(robot->Dt());
  for (;;) {
    auto now = Clock::now();
    while (now >= next) {
      lateness.Add(std::chrono::duration<double>(Clock::now() - next).count());
      robot->Tick();
      if (link) link->AfterTick();
      next += dt;
      // Far behind (a suspended process, an overloaded machine): resume
      // pacing from now instead of running ticks in a burst (the late tick
      // is counted as an overrun above).
      if (now - next > std::chrono::seconds(1)) next = now + dt;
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
    auto wait = std::chrono::duration_cast<std::chrono::nanoseconds>(next - Clock::now());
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
  const bool rest = BringToRest(*robot, link.get(), opts.max_rest_wait);
  StatusInfo st = robot->Status();
  std::string end =
      fmt::format("{} at ({:.2f}, {:.2f}, {:.1f}°) after {:.2f} s; {} collision{}",
                  rest ? "at rest" : "NOT at rest", st.pose.x, st.pose.y, st.pose.h * kDegPerRad,
                  st.time, st.collisions, st.collisions == 1 ? "" : "s");
  repl.reset();
  link.reset();
  const sim::LatenessSummary l = lateness.Summary();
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
