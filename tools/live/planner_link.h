// The planner link (`ilmr-run --listen unix:PATH | tcp:HOST:PORT`): JSON-RPC
// 2.0, one JSON message per line, for planners (an LLM agent, a GUI, a
// script). docs/LIVE.md is the protocol. Everything here runs on the live
// host's one thread between robot ticks, on non-blocking sockets, so no
// client can stall the robot:
//   - a Unix socket is made owner-only (0600); a TCP socket needs the token
//     written (owner-only) to the token file: `auth` is the first call;
//   - one client at a time controls (feed, load, stop, cont, break: the
//     first to call one of them while nobody controls takes control); the
//     others may read (status, variables, subscribe);
//   - a malformed or oversized (limits::kMaxRpcMessageBytes) message, or one
//     left half-written for limits::kRpcPartialMessageMs, gets an error reply;
//   - a client whose unread replies pass limits::kMaxRpcBacklogBytes is dropped;
//   - when the controlling client disconnects, the robot comes to a
//     controlled stop (`stop`), unless told to keep going.
#pragma once

#include <poll.h>

#include <chrono>
#include <deque>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tools/live/live_robot.h"

namespace ilmr::live {

struct LinkOptions {
  std::string listen;      // unix:PATH or tcp:HOST:PORT
  std::string token_file;  // TCP: where the token goes; empty: a default (see TokenFileFor)
  bool stop_on_disconnect = true;
  // The controlling client silent (no message) this long, in seconds: a
  // controlled stop (the task pauses, `cont` resumes it) and control released
  // (BAD-INPUTS P-10). 0: no heartbeat.
  double heartbeat_s = 0;
};

// The default token file of a TCP listen address:
// $XDG_RUNTIME_DIR (else $HOME) /ilmr-run-PORT.token.
std::string TokenFileFor(int port);

// An observer of the robot's stack: after each of its steps (and each step
// of a controlled stop) it sends pose notifications and times out
// half-written messages.
class PlannerLink : public host::StepObserver {
 public:
  // Binds and listens; nullptr with `error` set when it cannot.
  static std::unique_ptr<PlannerLink> Open(const LinkOptions& opts, LiveRobot& robot,
                                           std::string& error);
  ~PlannerLink() override;
  PlannerLink(const PlannerLink&) = delete;
  PlannerLink& operator=(const PlannerLink&) = delete;

  // The poll set: appends this link's descriptors; Ready() reads their revents.
  void AddFds(std::vector<pollfd>& fds);
  void Ready(const pollfd* fds, size_t n);
  void OnStep(const host::RobotStack& stack) override;
  // What it listens on, and (TCP) the token file, for the startup banner.
  std::string Describe() const;
  size_t Clients() const { return clients_.size(); }

 private:
  struct Client;
  struct Answered;
  using Answers = std::deque<Answered>;
  PlannerLink(LinkOptions opts, LiveRobot& robot);
  void Accept();
  void ReadFrom(Client& c);
  void Handle(Client& c, std::string_view line);
  void Reply(Client& c, const nlohmann::json& msg);
  void Flush(Client& c);
  void Drop(Client& c, const std::string& why);
  void Reap();
  // Control free again (the controller left or went silent, `why`), with a
  // controlled stop when `stop`; says so in the trace and returns "why: what".
  std::string ReleaseControl(Client& c, const std::string& why, bool stop);
  // The controlling client missed its heartbeat: a controlled stop, control released.
  void Expire(Client& c);
  void OnEvent(const Event& e);
  nlohmann::json Call(Client& c, const std::string& method, const nlohmann::json& params,
                      bool& is_error);
  bool TakeControl(Client& c, nlohmann::json& error);

  LinkOptions opts_;
  LiveRobot& robot_;
  int listen_fd_ = -1;
  bool tcp_ = false;
  std::string unix_path_;
  std::string token_;
  std::string describe_;
  std::vector<std::unique_ptr<Client>> clients_;
  // The sessions of clients that left, newest last, for `resume`.
  std::deque<std::pair<std::string, std::shared_ptr<Answers>>> left_;
  uint64_t controller_ = 0;  // client id, 0: nobody
  uint64_t next_id_ = 1;
  int listener_ = 0;
  size_t fd_begin_ = 0, fd_count_ = 0;
};

}  // namespace ilmr::live
