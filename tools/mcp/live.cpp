// Live sessions (live.h): the simulated robot of the live interpreter, or
// the planner link of an `ilmr-run --listen`, behind one interface.
#include "tools/mcp/live.h"

#include <fmt/format.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <deque>
#include <fstream>
#include <sstream>

#include "grammar/geometry.h"
#include "model/robot_model.h"
#include "simulator/world.h"
#include "tools/live/json_forms.h"
#include "tools/live/live_robot.h"
#include "tools/mcp/server.h"
#include "tools/rpc/limits.h"
#include "tools/rpc/rpc.h"
#include "tools/rpc/socket.h"

namespace ilmr::mcp {

using json = nlohmann::json;

namespace {

// Robot time a controlled stop may take to bring the robot to rest (the
// REPL's :quit waits as long).
constexpr double kMaxRestWait = 30;

bool IsBundled(const std::vector<std::string_view>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string Join(const std::vector<std::string_view>& names) {
  std::string out;
  for (std::string_view n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

// The events kept between two calls, at most kMaxMcpPendingEvents.
class EventQueue {
 public:
  void Push(json e) {
    events_.push_back(std::move(e));
    if (events_.size() > limits::kMaxMcpPendingEvents) {
      events_.pop_front();
      ++dropped_;
    }
  }
  json Take(size_t& dropped) {
    json out = json::array();
    for (json& e : events_) out.push_back(std::move(e));
    events_.clear();
    dropped = dropped_;
    dropped_ = 0;
    return out;
  }

 private:
  std::deque<json> events_;
  size_t dropped_ = 0;
};

// ---- the simulated robot -------------------------------------------------

class SimRobot final : public Robot {
 public:
  SimRobot(std::unique_ptr<live::LiveRobot> robot, std::string describe)
      : robot_(std::move(robot)), describe_(std::move(describe)) {
    listener_ = robot_->AddListener([this](const Event& e) { events_.Push(live::EventJson(e)); });
  }
  ~SimRobot() override { robot_->RemoveListener(listener_); }

  json Feed(const std::string& line) override {
    return live::LineResultJson(robot_->Session(), robot_->Feed(line));
  }
  json Load(const std::string& text) override {
    return live::LineResultJson(robot_->Session(), robot_->Load(text));
  }
  json Control(const std::string& what, const std::string& name) override {
    live::ControlResult r = what == "stop"    ? robot_->Stop()
                            : what == "cont"  ? robot_->Cont()
                            : what == "reset" ? robot_->Reset()
                                              : robot_->Break(name);
    json j{{"done", r.done}};
    if (!r.done) j["why"] = r.why;
    return j;
  }
  json Status() override { return live::StatusJson(robot_->Status()); }
  void Advance(Clock::time_point now) override {
    while (pacer_.Due(now)) {
      pacer_.Started();
      robot_->Tick();
    }
  }
  void ForceStop() override { robot_->Session().Machine().OutsideStop(); }
  // Unpaced: the session's robot comes to rest at once in robot time; the
  // pacer then starts again from now.
  bool BringToRest(double max_wait) override {
    const bool rest = robot_->BringToRest(nullptr, max_wait).at_rest;
    pacer_ = host::Pacer(robot_->Dt());
    return rest;
  }
  double RobotTime() override { return robot_->Now(); }
  json TakeEvents(size_t& dropped) override { return events_.Take(dropped); }
  std::string Broken() override { return {}; }
  std::string Describe() override { return describe_; }

 private:
  std::unique_ptr<live::LiveRobot> robot_;
  std::string describe_;
  int listener_ = 0;
  EventQueue events_;
  host::Pacer pacer_{robot_->Dt()};
};

// ---- the robot of an `ilmr-run --listen` -----------------------------------

// How long one call on the planner link may take before the link counts as
// broken (the live host answers between 10 ms ticks).
constexpr int kLinkReplyMs = 5000;

class LinkRobot final : public Robot {
 public:
  static std::unique_ptr<LinkRobot> Connect(const std::string& address,
                                            const std::string& token_file, std::string& error) {
    std::unique_ptr<LinkRobot> r(new LinkRobot());
    r->address_ = address;
    if (!address.starts_with("unix:") && !address.starts_with("tcp:"))
      return error = fmt::format(
                 "bad attach address `{}`: expected sim, unix:PATH or tcp:127.0.0.1:PORT", address),
             nullptr;
    std::optional<rpc::Address> a = rpc::ParseAddress(address, error);
    if (!a) return nullptr;
    // An agent may only reach a robot on this machine: loopback only.
    r->fd_ = rpc::Connect(*a, error, rpc::ConnectOptions{.loopback_only = true});
    if (r->fd_ < 0) return nullptr;
    if (a->kind == rpc::Address::Kind::kTcp && !r->Authenticate(token_file, error)) return nullptr;
    json st = r->Call("status", json::object());
    if (!st.contains("result"))
      return error = fmt::format("`{}` did not answer `status`: {}", address, r->broken_), nullptr;
    uint64_t tick = st["result"].value("tick", uint64_t{0});
    r->time_ = st["result"]["pose"].value("t", 0.0);
    json sub = r->Call("subscribe", {{"from_tick", tick + 1}, {"events", true}, {"pose_every", 0}});
    if (!sub.contains("result"))
      return error = fmt::format("`{}` did not answer `subscribe`", address), nullptr;
    return r;
  }
  ~LinkRobot() override {
    if (fd_ >= 0) close(fd_);
  }

  json Feed(const std::string& line) override { return Result(Call("feed", {{"line", line}})); }
  json Load(const std::string& text) override { return Result(Call("load", {{"text", text}})); }
  json Control(const std::string& what, const std::string& name) override {
    json params = json::object();
    if (what == "break" && !name.empty()) params["name"] = name;
    json reply = Call(what, params);
    if (reply.contains("result")) return {{"done", reply["result"].value("done", false)}};
    return {{"done", false}, {"why", reply["error"].value("message", broken_)}};
  }
  json Status() override {
    json s = Result(Call("status", json::object()));
    if (s.contains("pose")) time_ = s["pose"].value("t", time_);
    return s;
  }
  void Advance(Clock::time_point) override { Pump(0); }
  void ForceStop() override { (void)Call("stop", json::object()); }
  bool BringToRest(double max_wait) override {
    const auto deadline = Clock::now() + std::chrono::duration<double>(std::min(max_wait, 10.0));
    while (Clock::now() < deadline && broken_.empty()) {
      json s = Status();
      if (s.contains("pose") && std::fabs(s["pose"].value("v", 1.0)) < 1e-3) return true;
      Pump(50);
    }
    return false;
  }
  double RobotTime() override { return time_; }
  json TakeEvents(size_t& dropped) override { return events_.Take(dropped); }
  std::string Broken() override { return broken_; }
  std::string Describe() override { return "the robot of ilmr-run --listen " + address_; }

 private:
  LinkRobot() = default;

  // A result, or a tool error from the link's error.
  json Result(const json& reply) {
    if (reply.contains("result")) return reply["result"];
    throw ToolError{fmt::format("ilmr-run refused: {}", reply.contains("error")
                                                            ? reply["error"].value("message", "?")
                                                            : broken_)};
  }

  // TCP: `auth` with the token of `token_file` (ilmr-run's --token-file).
  bool Authenticate(const std::string& token_file, std::string& error) {
    std::ifstream in(token_file);
    std::string token;
    if (token_file.empty() || !(in >> token)) {
      error =
          fmt::format("`{}` needs its token: give token_file (ilmr-run's --token-file)", address_);
      return false;
    }
    json a = Call("auth", {{"token", token}});
    if (!a.contains("error")) return true;
    error = fmt::format("`{}` refused the token: {}", address_, a["error"].value("message", "?"));
    return false;
  }

  json Call(const std::string& method, const json& params) {
    if (!broken_.empty()) return {{"error", {{"message", broken_}}}};
    const uint64_t id = next_id_++;
    std::string line = rpc::Dump(rpc::Call(id, method, params)) + "\n";
    size_t sent = 0;
    const auto deadline = Clock::now() + std::chrono::milliseconds(kLinkReplyMs);
    while (sent < line.size()) {
      ssize_t n = send(fd_, line.data() + sent, line.size() - sent, MSG_NOSIGNAL);
      if (n > 0) {
        sent += static_cast<size_t>(n);
      } else if (n < 0 && (errno == EAGAIN || errno == EINTR) && Clock::now() < deadline) {
        pollfd p{fd_, POLLOUT, 0};
        poll(&p, 1, 50);
      } else {
        broken_ = fmt::format("the link to `{}` closed", address_);
        return {{"error", {{"message", broken_}}}};
      }
    }
    while (Clock::now() < deadline && broken_.empty()) {
      for (auto it = replies_.begin(); it != replies_.end(); ++it) {
        if (it->value("id", json()) == json(id)) {
          json r = std::move(*it);
          replies_.erase(it);
          return r;
        }
      }
      Pump(20);
    }
    if (broken_.empty())
      broken_ = fmt::format("`{}` did not answer `{}` in time", address_, method);
    return {{"error", {{"message", broken_}}}};
  }

  // Reads what has arrived (waiting up to `wait_ms`): replies are kept for
  // Call, event notifications queued.
  void Pump(int wait_ms) {
    if (fd_ < 0 || !broken_.empty()) return;
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, wait_ms) <= 0) return;
    char buf[65536];
    for (;;) {
      ssize_t n = recv(fd_, buf, sizeof buf, 0);
      if (n > 0) {
        in_.append(buf, static_cast<size_t>(n));
        if (in_.size() > limits::kMaxRpcBacklogBytes) {
          broken_ = fmt::format("`{}` sent more than it should", address_);
          return;
        }
        continue;
      }
      if (n == 0) broken_ = fmt::format("`{}` closed the link (ilmr-run ended?)", address_);
      break;
    }
    for (size_t nl = in_.find('\n'); nl != std::string::npos; nl = in_.find('\n')) {
      rpc::Message msg = rpc::Decode(std::string_view(in_).substr(0, nl));
      in_.erase(0, nl + 1);
      if (msg.kind == rpc::Message::Kind::kResponse)
        replies_.push_back(std::move(msg.body));
      else if (msg.kind == rpc::Message::Kind::kNotification && msg.method == "event")
        events_.Push(std::move(msg.params));
    }
  }

  std::string address_;
  int fd_ = -1;
  uint64_t next_id_ = 1;
  std::string in_;
  std::vector<json> replies_;
  EventQueue events_;
  std::string broken_;
  double time_ = 0;
};

}  // namespace

struct LiveSessions::Session {
  std::string id;
  std::string owner;
  std::unique_ptr<Robot> robot;
  Clock::time_point last_call;
  // Set once the silence timeout stopped the robot (until the next call).
  bool silence_stopped = false;
  // Notes of the server itself (silence stop, time limit), given with the
  // events of the next answer.
  json notes = json::array();
};

LiveSessions::LiveSessions(LiveOptions opts) : opts_(opts) {
  ticker_ = std::thread([this] { TickerLoop(); });
}

LiveSessions::~LiveSessions() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    quit_ = true;
    for (auto& [id, s] : sessions_) {
      s->robot->ForceStop();
      s->robot->BringToRest(kMaxRestWait);
    }
    sessions_.clear();
  }
  wake_.notify_all();
  ticker_.join();
}

void LiveSessions::TickerLoop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!quit_) {
    const auto now = Clock::now();
    for (auto it = sessions_.begin(); it != sessions_.end();) {
      Session& s = *it->second;
      s.robot->Advance(now);
      const double silent = std::chrono::duration<double>(now - s.last_call).count();
      if (!s.silence_stopped && silent > opts_.silence_timeout) {
        s.robot->ForceStop();
        s.silence_stopped = true;
        s.notes.push_back(fmt::format(
            "no call on this session for {:.1f} s (silence timeout {:.1f} s): the robot was "
            "brought to a controlled stop; `cont` resumes",
            silent, opts_.silence_timeout));
      }
      if (s.robot->RobotTime() > opts_.max_session_time || !s.robot->Broken().empty()) {
        // Ended without a call to answer: the owner's next call is told why.
        std::string why = s.robot->Broken().empty()
                              ? fmt::format(
                                    "it ran {:.0f} s of robot time, the limit "
                                    "(limits::kMaxMcpSessionTime); the robot was brought "
                                    "to a controlled stop",
                                    opts_.max_session_time)
                              : s.robot->Broken();
        s.robot->ForceStop();
        const bool rest = s.robot->BringToRest(kMaxRestWait);
        if (ended_.size() >= 64) ended_.erase(ended_.begin());
        ended_[s.id] = why + (rest ? "" : " (it did NOT come to rest)");
        it = sessions_.erase(it);
        continue;
      }
      ++it;
    }
    wake_.wait_for(lock, std::chrono::milliseconds(sessions_.empty() ? 200 : 5));
  }
}

LiveSessions::Session& LiveSessions::Find(const std::string& owner, const std::string& id) {
  auto it = sessions_.find(id);
  if (auto e = ended_.find(id); it == sessions_.end() && e != ended_.end())
    throw ToolError{fmt::format("live session `{}` has ended: {}", id, e->second)};
  if (it == sessions_.end() || it->second->owner != owner)
    throw ToolError{
        fmt::format("no live session `{}`; start_session gives one (sessions end on "
                    "end_session, when their client disconnects, or after {:.0f} s "
                    "of robot time)",
                    id, opts_.max_session_time)};
  Session& s = *it->second;
  s.last_call = Clock::now();
  s.silence_stopped = false;
  return s;
}

json LiveSessions::Answer(Session& s, json result) {
  size_t dropped = 0;
  json out = std::move(result);
  out["session"] = s.id;
  out["time"] = s.robot->RobotTime();
  out["events"] = s.robot->TakeEvents(dropped);
  out["events_dropped"] = dropped;
  out["notes"] = std::move(s.notes);
  s.notes = json::array();
  return out;
}

json LiveSessions::Start(const std::string& owner, const StartRequest& req) {
  std::unique_ptr<Robot> robot;
  std::string robot_name = req.robot, world_name = req.world;
  if (req.attach.empty() || req.attach == "sim") {
    if (!IsBundled(BundledRobotNames(), req.robot))
      throw ToolError{fmt::format("unknown robot `{}`; bundled robots are {}", req.robot,
                                  Join(BundledRobotNames()))};
    if (!IsBundled(sim::BundledWorldNames(), req.world))
      throw ToolError{fmt::format("unknown world `{}`; bundled worlds are {}", req.world,
                                  Join(sim::BundledWorldNames()))};
    live::LiveOptions lo;
    lo.robot = req.robot;
    lo.world = req.world;
    lo.seed = req.seed;
    std::ostringstream err;
    std::string error;
    auto lr = live::LiveRobot::Create(lo, err, error);
    if (!lr) throw ToolError{fmt::format("cannot start the robot: {}\n{}", error, err.str())};
    robot = std::make_unique<SimRobot>(std::move(lr), fmt::format("{} in {} (simulated, seed {})",
                                                                  req.robot, req.world, req.seed));
  } else {
    std::string error;
    robot = LinkRobot::Connect(req.attach, req.token_file, error);
    if (!robot) throw ToolError{error};
    robot_name.clear();
    world_name.clear();
  }
  // The task is checked before the session exists: one that fails the
  // checker is refused with its diagnostics, and nothing moves.
  json loaded;
  if (!req.task.empty()) {
    loaded = robot->Load(req.task);
    if (loaded.value("status", "") != "accepted") {
      std::string text;
      for (const json& d : loaded["diagnostics"]) text += d.value("text", "") + "\n";
      throw ToolError{fmt::format("the task was refused, no session started: {}\n{}",
                                  loaded.value("message", ""), text)};
    }
  }
  std::lock_guard<std::mutex> lock(mu_);
  if (sessions_.size() >= opts_.max_sessions)
    throw ToolError{
        fmt::format("{} live sessions are open, the limit (limits::"
                    "kMaxMcpLiveSessions); end_session one first",
                    sessions_.size())};
  auto s = std::make_unique<Session>();
  s->id = fmt::format("s{}-{}", next_id_++, RandomHex(8));
  s->owner = owner;
  s->robot = std::move(robot);
  s->last_call = Clock::now();
  Session& ref = *s;
  sessions_[s->id] = std::move(s);
  json out{{"robot", robot_name},
           {"world", world_name},
           {"seed", req.seed},
           {"describe", ref.robot->Describe()},
           {"silence_timeout", opts_.silence_timeout},
           {"max_session_time", opts_.max_session_time}};
  if (!loaded.is_null()) out["task"] = loaded;
  wake_.notify_all();
  return Answer(ref, std::move(out));
}

json LiveSessions::Feed(const std::string& owner, const std::string& id, const std::string& line) {
  std::lock_guard<std::mutex> lock(mu_);
  Session& s = Find(owner, id);
  return Answer(s, s.robot->Feed(line));
}

json LiveSessions::Load(const std::string& owner, const std::string& id, const std::string& text) {
  std::lock_guard<std::mutex> lock(mu_);
  Session& s = Find(owner, id);
  return Answer(s, s.robot->Load(text));
}

json LiveSessions::Status(const std::string& owner, const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  Session& s = Find(owner, id);
  return Answer(s, {{"status", s.robot->Status()}});
}

json LiveSessions::Control(const std::string& owner, const std::string& id, const std::string& what,
                           const std::string& name) {
  std::lock_guard<std::mutex> lock(mu_);
  Session& s = Find(owner, id);
  json r = s.robot->Control(what, name);
  return Answer(s, std::move(r));
}

json LiveSessions::Finish(Session& s, const std::string& why) {
  s.robot->ForceStop();
  const bool rest = s.robot->BringToRest(kMaxRestWait);
  json st = s.robot->Status();
  json out{{"ended", why}, {"at_rest", rest}, {"status", st}};
  if (st.contains("pose")) {
    const json& p = st["pose"];
    out["summary"] =
        fmt::format("{} at ({:.2f}, {:.2f}, {:.1f}°) after {:.2f} s; {} collision(s)",
                    rest ? "at rest" : "NOT at rest", p.value("x", 0.0), p.value("y", 0.0),
                    p.value("h_deg", 0.0), p.value("t", 0.0), st.value("collisions", size_t{0}));
  }
  return Answer(s, std::move(out));
}

json LiveSessions::End(const std::string& owner, const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  Session& s = Find(owner, id);
  json out = Finish(s, "end_session");
  sessions_.erase(id);
  return out;
}

void LiveSessions::EndAllOf(const std::string& owner) {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto it = sessions_.begin(); it != sessions_.end();) {
    if (it->second->owner == owner) {
      (void)Finish(*it->second, "client disconnected");
      it = sessions_.erase(it);
    } else {
      ++it;
    }
  }
}

size_t LiveSessions::CountOf(const std::string& owner) {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<size_t>(std::count_if(
      sessions_.begin(), sessions_.end(), [&](const auto& p) { return p.second->owner == owner; }));
}

size_t LiveSessions::Count() {
  std::lock_guard<std::mutex> lock(mu_);
  return sessions_.size();
}

}  // namespace ilmr::mcp
