// Fuzz target `link`: bytes from a planner → the planner link of
// `ilmr-run --listen unix:PATH` (tools/live/planner_link.h, docs/LIVE.md)
// on a live robot (moro in the open world), over a real Unix socket, as
// LiveHost drives it: the bytes arrive in chunks (the first byte picks the
// chunk size, 1…64 bytes or all at once, so framing is exercised), one robot
// tick (the link sees it as an observer of the stack) after each chunk, then 40 more ticks, then
// the client hangs up and the robot gets 20 ticks to react.
// Properties: never a crash, hang or uncaught exception; every line the
// link writes back is a JSON-RPC 2.0 object (a reply with an id, or a
// notification with a method); the link never holds more than one client
// after the hang-up.
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_stack.h"
#include "tests/common/temp_dir.h"
#include "tools/live/live_robot.h"
#include "tools/live/planner_link.h"

namespace {

using ilmr::fuzz::Violation;

// Every complete line the link wrote must be JSON-RPC 2.0.
void CheckReplies(std::string& got) {
  size_t nl;
  while ((nl = got.find('\n')) != std::string::npos) {
    const std::string line = got.substr(0, nl);
    got.erase(0, nl + 1);
    nlohmann::json m = nlohmann::json::parse(line, nullptr, false);
    if (m.is_discarded() || !m.is_object())
      Violation("the link wrote a line that is no JSON object: " + line);
    if (m.value("jsonrpc", "") != "2.0")
      Violation("the link wrote a line without jsonrpc 2.0: " + line);
    if (!m.contains("id") && !m.contains("method"))
      Violation("a reply with no id and no method: " + line);
    if (m.contains("id") && !m.contains("result") && !m.contains("error"))
      Violation("a reply with neither result nor error: " + line);
  }
}

void Drain(int fd, std::string& got) {
  char buf[65536];
  for (;;) {
    ssize_t n = recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    if (n <= 0) break;
    got.append(buf, static_cast<size_t>(n));
  }
  CheckReplies(got);
}

void Service(ilmr::live::PlannerLink& link) {
  std::vector<pollfd> fds;
  link.AddFds(fds);
  if (::poll(fds.data(), fds.size(), 0) > 0) link.Ready(fds.data(), fds.size());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ilmr;
  if (size == 0 || size > 8192) return 0;
  // The socket lives in the process's own temporary folder, removed at exit.
  static const ilmr::test::TempDir dir("ilmr-fuzz-link");
  static const std::string path = dir.File("link.sock");
  live::LiveOptions lo;
  lo.robot = "moro";
  lo.world = "open";
  lo.stdlib = false;
  std::ostringstream err;
  std::string error;
  std::unique_ptr<live::LiveRobot> robot = live::LiveRobot::Create(lo, err, error);
  if (!robot) Violation("the live robot did not start: " + error);
  live::LinkOptions opts;
  opts.listen = "unix:" + path;
  std::unique_ptr<live::PlannerLink> link = live::PlannerLink::Open(opts, *robot, error);
  if (!link) Violation("the planner link did not open: " + error);

  int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  path.copy(addr.sun_path, sizeof addr.sun_path - 1);
  if (fd < 0 || ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0)
    Violation("cannot connect to the planner link");
  Service(*link);  // accept

  const size_t chunk = data[0] >= 192 ? size : 1 + data[0] % 64;
  std::string got;
  for (size_t at = 1; at < size; at += chunk) {
    const size_t n = std::min(chunk, size - at);
    if (::send(fd, data + at, n, MSG_NOSIGNAL) < 0) break;  // dropped by the link
    Service(*link);
    robot->Tick();
    Drain(fd, got);
  }
  for (int i = 0; i < 40; ++i) {
    Service(*link);
    robot->Tick();
    Drain(fd, got);
  }
  ::close(fd);
  for (int i = 0; i < 20; ++i) {
    Service(*link);
    robot->Tick();
  }
  if (link->Clients() > 1) Violation("the link kept clients that hung up");
  return 0;
}
