// start_session's `attach`: a live session on the robot of a real
// `ilmr-run --listen` (its planner link, docs/LIVE.md), over a Unix socket
// and over TCP on 127.0.0.1 with the token file; and the addresses it
// refuses. The ilmr-run processes are started and ended here (SIGTERM: a
// controlled stop there too), each bounded in time.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "tests/common/temp_dir.h"
#include "tools/mcp/server.h"

extern char** environ;

namespace ilmr::mcp {
namespace {

using namespace std::chrono_literals;

// One `ilmr-run --listen ADDR` child, ended on destruction.
class IlmrRun {
 public:
  explicit IlmrRun(std::vector<std::string> args) {
    std::vector<char*> argv;
    args.insert(args.begin(), ILMR_RUN_BIN);
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    EXPECT_EQ(posix_spawn(&pid_, ILMR_RUN_BIN, &fa, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&fa);
  }
  ~IlmrRun() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 100 && waitpid(pid_, &status, WNOHANG) == 0; ++i)
      std::this_thread::sleep_for(50ms);
    if (waitpid(pid_, &status, WNOHANG) == 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
    }
  }

 private:
  pid_t pid_ = -1;
};

bool WaitForFile(const std::string& path, std::chrono::milliseconds limit = 20000ms) {
  auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    std::error_code ec;
    if (std::filesystem::exists(path, ec) && std::filesystem::file_size(path, ec) > 0) return true;
    struct stat st {};
    if (stat(path.c_str(), &st) == 0 && S_ISSOCK(st.st_mode)) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

class Attach : public ::testing::Test {
 protected:
  Attach() : server_(Options()) {
    conn_.id = "agent";
    server_.Handle(conn_, {{"jsonrpc", "2.0"},
                           {"id", 0},
                           {"method", "initialize"},
                           {"params", {{"protocolVersion", "2025-06-18"}}}});
  }
  static ServerOptions Options() {
    ServerOptions o;
    o.data_dir = ILMR_SOURCE_DIR;
    return o;
  }
  json Call(const std::string& tool, json args) {
    return server_
        .Handle(conn_, {{"jsonrpc", "2.0"},
                        {"id", ++id_},
                        {"method", "tools/call"},
                        {"params", {{"name", tool}, {"arguments", args}}}})
        .value()
        .value("result", json::object());
  }
  // Drives the attached robot: a checked line, a rejected one, stop, end.
  void Drive(const std::string& session) {
    // Every answer hands out the events that came since the last one (the
    // feeds' too), so all of them are collected.
    json events = json::array();
    auto keep = [&](const json& answer) {
      for (const json& e : answer["structuredContent"].value("events", json::array()))
        events.push_back(e);
    };
    json fed = Call("feed", {{"session", session}, {"lines", {"speed(0.5)", "g = goahead(3)"}}});
    ASSERT_EQ(fed.value("isError", true), false) << fed.dump();
    EXPECT_EQ(fed["structuredContent"]["results"][1]["status"], "accepted");
    keep(fed);
    json bad = Call("feed", {{"session", session}, {"line", "speed(7)"}});
    EXPECT_EQ(bad["structuredContent"]["results"][0]["diagnostics"][0]["id"], "CheckSpeedAboveMax");
    keep(bad);
    bool moving = false;
    auto until = std::chrono::steady_clock::now() + 20s;
    while (!moving && std::chrono::steady_clock::now() < until) {
      json answer = Call("status", {{"session", session}});
      keep(answer);
      json st = answer["structuredContent"];
      moving = st["status"]["pose"]["v"].get<double>() > 0.3;
      std::this_thread::sleep_for(50ms);
    }
    EXPECT_TRUE(moving);
    bool started = false;
    for (const json& e : events) started = started || e.value("event", "") == "command_started";
    EXPECT_TRUE(started) << events.dump();  // the link's events come through
    EXPECT_TRUE(Call("stop", {{"session", session}})["structuredContent"]["done"]);
    json end = Call("end_session", {{"session", session}});
    EXPECT_TRUE(end["structuredContent"]["at_rest"]) << end.dump();
  }
  Server server_;
  Connection conn_;
  int id_ = 0;
  // The socket and token files of the test's ilmr-run, removed after it.
  test::TempDir tmp_{"ilmr-mcp-attach"};
  const std::filesystem::path dir_ = tmp_.Path();
};

TEST_F(Attach, TheRobotOfAnIlmrRunListenOnAUnixSocket) {
  const std::string sock = (dir_ / "run.sock").string();
  IlmrRun run({"--listen", "unix:" + sock, "--world", "open"});
  ASSERT_TRUE(WaitForFile(sock));
  // The socket file appears at bind(), a moment before listen(): retry briefly.
  json r;
  for (int i = 0; i < 50; ++i) {
    r = Call("start_session", {{"attach", "unix:" + sock}});
    if (r.value("isError", true) == false) break;
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_EQ(r.value("isError", true), false) << r.dump();
  EXPECT_NE(r["structuredContent"]["describe"].get<std::string>().find("ilmr-run --listen"),
            std::string::npos);
  Drive(r["structuredContent"]["session"]);
}

TEST_F(Attach, TheRobotOfAnIlmrRunListenOnLoopbackTcpWithItsToken) {
  const std::string token = (dir_ / "token").string();
  // A free port: bind 0, read it, close (ilmr-run binds it right after).
  int port = 0;
  {
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    socklen_t len = sizeof a;
    getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    port = ntohs(a.sin_port);
    close(fd);
  }
  const std::string addr = "tcp:127.0.0.1:" + std::to_string(port);
  IlmrRun run({"--listen", addr, "--token-file", token});
  ASSERT_TRUE(WaitForFile(token));
  std::this_thread::sleep_for(100ms);
  json no_token = Call("start_session", {{"attach", addr}});
  EXPECT_EQ(no_token.value("isError", false), true);
  EXPECT_NE(no_token["content"][0]["text"].get<std::string>().find("token"), std::string::npos);
  json r = Call("start_session", {{"attach", addr}, {"token_file", token}});
  ASSERT_EQ(r.value("isError", true), false) << r.dump();
  Drive(r["structuredContent"]["session"]);
}

TEST_F(Attach, OnlyThisMachinesRobotsCanBeReached) {
  for (const char* bad : {"tcp:10.0.0.1:7000", "tcp:example.org:7000", "ssh:robot", "unix:"}) {
    json r = Call("start_session", {{"attach", bad}});
    EXPECT_EQ(r.value("isError", false), true) << bad;
  }
  json r = Call("start_session", {{"attach", "tcp:10.0.0.1:7000"}});
  EXPECT_NE(r["content"][0]["text"].get<std::string>().find("not a loopback"), std::string::npos);
  json gone = Call("start_session", {{"attach", "unix:" + (dir_ / "none.sock").string()}});
  EXPECT_NE(gone["content"][0]["text"].get<std::string>().find("cannot connect"),
            std::string::npos);
}

}  // namespace
}  // namespace ilmr::mcp
