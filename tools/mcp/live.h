// ilmr-mcp's live sessions: a robot an agent drives line by line, as a
// planner drives `ilmr-run --listen` (docs/LIVE.md). A session is either
//   - "sim": the live interpreter's own simulated robot (tools/live's
//     LiveRobot: the compile pipeline, LiveSession, the HAL and the runtime,
//     what `ilmr-run --live` runs), ticked here at 100 Hz on the wall clock
//     by one ticker thread; or
//   - "link": the robot an `ilmr-run --listen unix:PATH|tcp:HOST:PORT` is
//     attached to (simulated or ROS 2), through its planner link, where that
//     process paces the robot and this one forwards the calls.
// Safety, whatever the kind:
//   - every line and task goes through the checker first (LiveSession::Feed
//     and FeedTask, or the planner link's, which are the same); a task that
//     fails it is refused and the session is not started;
//   - what runs goes through the same HAL refusals as `ilmr-run` (the same
//     LiveRobot, the same runtime);
//   - a session with no call for `silence_timeout` seconds is brought to a
//     controlled stop (the event list says so); when its client disconnects
//     it is stopped, brought to rest and ended; one that has run
//     limits::kMaxMcpSessionTime of robot time is stopped and ended;
//   - at most limits::kMaxMcpLiveSessions sessions at once.
// Answers carry the events since the previous call on the session.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "model/robot_model.h"
#include "simulator/world.h"
#include "tools/mcp/limits.h"

namespace ilmr::mcp {

using Clock = std::chrono::steady_clock;

struct LiveOptions {
  double silence_timeout = limits::kMcpSilenceS;  // s without a call: controlled stop
  double max_session_time = limits::kMaxMcpSessionTime;
  size_t max_sessions = limits::kMaxMcpLiveSessions;
};

struct StartRequest {
  std::string robot{kDefaultRobot};       // a bundled robot (sim)
  std::string world{sim::kDefaultWorld};  // a bundled world (sim)
  uint64_t seed = 1;
  std::string task;  // a whole task to start with (checked first), or empty
  // "" or "sim": the simulator here; else the planner link address of an
  // `ilmr-run --listen` (unix:PATH or tcp:HOST:PORT) and, for TCP, its token file.
  std::string attach;
  std::string token_file;
};

// What drives one session's robot (live.cpp: SimRobot, LinkRobot).
class Robot {
 public:
  virtual ~Robot() = default;
  // The planner link's result forms (docs/LIVE.md): feed/load
  // {"status","message","diagnostics","commands"}; control {"done","why"};
  // status as `status`.
  virtual nlohmann::json Feed(const std::string& line) = 0;
  virtual nlohmann::json Load(const std::string& text) = 0;
  virtual nlohmann::json Control(const std::string& what, const std::string& name) = 0;
  virtual nlohmann::json Status() = 0;
  // Runs what is due by `now` (sim: ticks; link: reads the socket).
  virtual void Advance(Clock::time_point now) = 0;
  // The hard controlled stop (also during a priority block): the VM's
  // OutsideStop; for a link, `stop`.
  virtual void ForceStop() = 0;
  // After ForceStop: runs until the robot stands still (at most `max_wait`
  // s of robot time); true when it does.
  virtual bool BringToRest(double max_wait) = 0;
  virtual double RobotTime() = 0;
  // Events since the last call, in order (at most kMaxMcpPendingEvents kept).
  virtual nlohmann::json TakeEvents(size_t& dropped) = 0;
  // A link whose process went away: why; empty while it works.
  virtual std::string Broken() = 0;
  virtual std::string Describe() = 0;  // "moro in office (simulated)"
};

class LiveSessions {
 public:
  // Starts the ticker thread.
  explicit LiveSessions(LiveOptions opts);
  // Every session: controlled stop, to rest, ended.
  ~LiveSessions();
  LiveSessions(const LiveSessions&) = delete;
  LiveSessions& operator=(const LiveSessions&) = delete;

  // The tools' work; a refusal throws ToolError (server.h) with the reason.
  // Each answer has "session", "tick"/"time" and "events" (+ "events_dropped").
  nlohmann::json Start(const std::string& owner, const StartRequest& req);
  nlohmann::json Feed(const std::string& owner, const std::string& id, const std::string& line);
  nlohmann::json Load(const std::string& owner, const std::string& id, const std::string& text);
  nlohmann::json Status(const std::string& owner, const std::string& id);
  nlohmann::json Control(const std::string& owner, const std::string& id, const std::string& what,
                         const std::string& name);
  nlohmann::json End(const std::string& owner, const std::string& id);
  // The client `owner` has gone: each of its sessions stops, comes to rest
  // and ends.
  void EndAllOf(const std::string& owner);
  size_t Count();
  // The sessions of one client.
  size_t CountOf(const std::string& owner);
  const LiveOptions& Options() const { return opts_; }

 private:
  struct Session;
  Session& Find(const std::string& owner, const std::string& id);  // under mu_
  nlohmann::json Answer(Session& s, nlohmann::json result);
  nlohmann::json Finish(Session& s, const std::string& why);
  void TickerLoop();

  LiveOptions opts_;
  std::mutex mu_;
  std::map<std::string, std::unique_ptr<Session>> sessions_;
  // Why sessions the server ended itself ended (time limit, a broken link),
  // for the owner's next call; the last 64.
  std::map<std::string, std::string> ended_;
  uint64_t next_id_ = 1;
  bool quit_ = false;
  std::condition_variable wake_;
  std::thread ticker_;
};

}  // namespace ilmr::mcp
