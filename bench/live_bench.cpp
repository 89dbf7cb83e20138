// The planner link as a planner sees it: a real `ilmr-run --listen` over a
// Unix socket (the binary users run, simulated robot paced to the wall
// clock), with 1,000 commands active, and a client that measures
//   - feed → ack: from writing a `feed` request to reading its reply;
//   - feed → first tick: from writing it to the `command_started` event of
//     the command it added (the command starts on the robot's next tick, so
//     this includes waiting for it: 100 Hz ticks, 10 ms apart).
// p50 and p99 are counters; bench/README.md records the figures.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

class Link {
 public:
  Link() {
    path_ = "/tmp/ilmr-live-bench-" + std::to_string(getpid()) + ".sock";
    const char* argv[] = {ILMR_RUN_PATH, "--listen", nullptr, nullptr};
    std::string listen = "unix:" + path_;
    argv[2] = listen.c_str();
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn(&pid_, ILMR_RUN_PATH, &fa, nullptr, const_cast<char**>(argv), environ);
    posix_spawn_file_actions_destroy(&fa);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path_.c_str(), sizeof addr.sun_path - 1);
    for (int i = 0; i < 200 && fd_ < 0; ++i) {
      int fd = socket(AF_UNIX, SOCK_STREAM, 0);
      if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) {
        fd_ = fd;
      } else {
        close(fd);
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
  }
  ~Link() {
    if (fd_ >= 0) close(fd_);
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      int st = 0;
      waitpid(pid_, &st, 0);
    }
  }
  bool ok() const { return fd_ >= 0; }

  void Send(const std::string& method, json params) {
    std::string line =
        json{{"jsonrpc", "2.0"}, {"id", ++id_}, {"method", method}, {"params", std::move(params)}}
            .dump() +
        "\n";
    size_t off = 0;
    while (off < line.size()) {
      ssize_t n = write(fd_, line.data() + off, line.size() - off);
      if (n <= 0) return;
      off += static_cast<size_t>(n);
    }
  }
  json Read() {
    for (;;) {
      size_t nl = buf_.find('\n');
      if (nl != std::string::npos) {
        json j = json::parse(buf_.substr(0, nl), nullptr, false);
        buf_.erase(0, nl + 1);
        return j;
      }
      char tmp[65536];
      ssize_t n = read(fd_, tmp, sizeof tmp);
      if (n <= 0) return json();
      buf_.append(tmp, static_cast<size_t>(n));
    }
  }
  // The reply to the last request (notifications before it are passed to `seen`).
  template <typename F>
  json Reply(F&& seen) {
    for (;;) {
      json j = Read();
      if (j.is_null() || j.contains("id")) return j;
      seen(j);
    }
  }
  json Call(const std::string& method, json params = json::object()) {
    Send(method, std::move(params));
    return Reply([](const json&) {});
  }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  int64_t id_ = 0;
  std::string path_;
  std::string buf_;
};

// 1,000 door finders that run until they see a door (the open world has none).
bool Load1000(Link& link, benchmark::State& state) {
  std::string task;
  for (int i = 0; i < 1000; ++i)
    task += "d" + std::to_string(i) + " = sensor(scanner, door, left)\n";
  json r = link.Call("load", {{"text", task}});
  if (r["result"]["status"] != "accepted") {
    state.SkipWithError("the 1,000 commands were not accepted");
    return false;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  json st = link.Call("status");
  size_t active = st["result"]["commands"].size();
  state.counters["active_commands"] = static_cast<double>(active);
  if (active < 1000) {
    state.SkipWithError("fewer than 1,000 commands are active");
    return false;
  }
  return true;
}

void Percentiles(benchmark::State& state, std::vector<double>& us) {
  if (us.empty()) return;
  std::sort(us.begin(), us.end());
  state.counters["p50_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  state.counters["max_us"] = us.back();
}

void BM_FeedToAck(benchmark::State& state) {
  Link link;
  if (!link.ok()) return state.SkipWithError("ilmr-run --listen did not start");
  if (!Load1000(link, state)) return;
  std::vector<double> us;
  int i = 0;
  for (auto _ : state) {
    auto t0 = Clock::now();
    link.Send("feed", {{"line", "x = " + std::to_string(++i)}});
    json r = link.Reply([](const json&) {});
    auto t1 = Clock::now();
    if (r["result"]["status"] != "accepted") return state.SkipWithError("a feed was not accepted");
    double d = std::chrono::duration<double, std::micro>(t1 - t0).count();
    us.push_back(d);
    state.SetIterationTime(d / 1e6);
  }
  Percentiles(state, us);
}
BENCHMARK(BM_FeedToAck)->UseManualTime()->Iterations(2000)->Unit(benchmark::kMicrosecond);

void BM_FeedToFirstTick(benchmark::State& state) {
  Link link;
  if (!link.ok()) return state.SkipWithError("ilmr-run --listen did not start");
  if (!Load1000(link, state)) return;
  link.Call("subscribe", {{"pose_every", 0}});
  std::vector<double> us;
  for (auto _ : state) {
    auto t0 = Clock::now();
    link.Send("feed", {{"line", "speed(0.3)"}});
    json started;
    int64_t want = -1;
    std::vector<json> early;
    json r = link.Reply([&](const json& n) { early.push_back(n); });
    if (r["result"]["status"] != "accepted") return state.SkipWithError("a feed was not accepted");
    want = r["result"]["commands"][0]["id"].get<int64_t>();
    auto is_start = [&](const json& n) {
      return n["method"] == "event" && n["params"]["event"] == "command_started" &&
             n["params"].value("command", -1) == want;
    };
    bool found = std::any_of(early.begin(), early.end(), is_start);
    while (!found) {
      json n = link.Read();
      if (n.is_null()) return state.SkipWithError("the link closed");
      found = is_start(n);
    }
    auto t1 = Clock::now();
    double d = std::chrono::duration<double, std::micro>(t1 - t0).count();
    us.push_back(d);
    state.SetIterationTime(d / 1e6);
  }
  Percentiles(state, us);
}
BENCHMARK(BM_FeedToFirstTick)->UseManualTime()->Iterations(500)->Unit(benchmark::kMicrosecond);

// feed → the command's first HAL output: from writing `feed("g = goahead(0.05)")`
// to the first pose notification (one per tick) whose `cmd_v`, the speed the
// HAL commands the drive, is above zero; the robot is brought back to rest
// between samples (not timed).
void BM_FeedToFirstHalOutput(benchmark::State& state) {
  Link link;
  if (!link.ok()) return state.SkipWithError("ilmr-run --listen did not start");
  if (!Load1000(link, state)) return;
  link.Call("subscribe", {{"pose_every", 0.01}, {"events", false}});
  std::vector<double> us;
  auto moving = [](const json& n) {
    return n["method"] == "pose" && n["params"].value("cmd_v", 0.0) > 0;
  };
  for (auto _ : state) {
    auto t0 = Clock::now();
    link.Send("feed", {{"line", "g = goahead(0.05)"}});
    std::vector<json> early;
    json r = link.Reply([&](const json& n) { early.push_back(n); });
    if (r["result"]["status"] != "accepted") return state.SkipWithError("a feed was not accepted");
    bool found = false;  // a pose before the reply is from before the feed: not counted
    while (!found) {
      json n = link.Read();
      if (n.is_null()) return state.SkipWithError("the link closed");
      found = moving(n);
    }
    auto t1 = Clock::now();
    double d = std::chrono::duration<double, std::micro>(t1 - t0).count();
    us.push_back(d);
    state.SetIterationTime(d / 1e6);
    // At rest again (the 5 cm are driven and the ramp is over) before the next sample.
    for (int still = 0; still < 20;) {
      json n = link.Read();
      if (n.is_null()) return state.SkipWithError("the link closed");
      if (n["method"] != "pose") continue;
      const bool rest =
          n["params"].value("cmd_v", 1.0) == 0 && std::abs(n["params"].value("v", 1.0)) < 1e-3;
      still = rest ? still + 1 : 0;
    }
  }
  Percentiles(state, us);
}
BENCHMARK(BM_FeedToFirstHalOutput)->UseManualTime()->Iterations(100)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
