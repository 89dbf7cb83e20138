// The planner link (planner_link.h): sockets, framing, JSON-RPC dispatch.
#include "tools/live/planner_link.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <deque>

#include "grammar/limits.h"
#include "tools/live/json_forms.h"
#include "tools/random_hex.h"
#include "tools/rpc/limits.h"
#include "tools/rpc/rpc.h"
#include "tools/rpc/socket.h"

namespace ilmr::live {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

struct PlannerLink::Client {
  uint64_t id = 0;
  int fd = -1;
  std::string in;           // bytes of the message being read
  bool discarding = false;  // an oversized message: skip to its newline
  Clock::time_point partial_since{};
  Clock::time_point heard{};  // its last message (the heartbeat)
  std::string out;            // replies not yet written
  size_t out_sent = 0;
  bool authed = false;
  bool closed = false;
  bool events = false;      // subscribed to events
  uint64_t pose_every = 0;  // ticks between pose notifications (0: none)
  uint64_t next_pose = 0;
  std::optional<uint64_t> replay_from;  // subscribe: events to send after its reply
  bool drop_after_reply = false;        // a failed `auth`
  // Its session (BAD-INPUTS P-13): an id of its own, handed out at connect
  // (`status`), which a reconnecting client names in `resume` to take its
  // answered requests over. `answered` holds the replies of its last
  // kRememberedRequests requests that change the robot's state, by id: a
  // retried request (the same id, method and params) gets the same reply and
  // is not run again (P-07).
  std::string session;
  std::shared_ptr<Answers> answered;
};

struct PlannerLink::Answered {
  std::string id, request;
  json reply;
};

namespace {

// How many answered requests that change the robot's state each session's
// retries are checked against, and how many sessions of clients that left
// are kept for a `resume`.
constexpr size_t kRememberedRequests = 256;
constexpr size_t kRememberedSessions = 16;

bool Mutating(const std::string& method) {
  return method == "feed" || method == "load" || method == "stop" || method == "cont" ||
         method == "break" || method == "reset";
}

// The link's JSON-RPC: `"id": null` is a request, params an object, one
// message per line.
constexpr rpc::Dialect kDialect{
    .null_id = true, .array_params = false, .framing_hint = "one message per line"};

bool SameToken(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

// Writes `token` to `path`, readable by its owner only; refuses a file
// (or link) someone else owns.
bool WriteTokenFile(const std::string& path, const std::string& token, std::string& error) {
  int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) return error = fmt::format("cannot write `{}`: {}", path, strerror(errno)), false;
  struct stat st {};
  bool ok =
      fstat(fd, &st) == 0 && st.st_uid == getuid() && S_ISREG(st.st_mode) && fchmod(fd, 0600) == 0;
  std::string line = token + "\n";
  ok = ok && write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  close(fd);
  if (!ok) error = fmt::format("cannot write `{}` as an owner-only file", path);
  return ok;
}

}  // namespace

std::string TokenFileFor(int port) {
  const char* dir = std::getenv("XDG_RUNTIME_DIR");
  if (dir == nullptr || *dir == 0) dir = std::getenv("HOME");
  if (dir == nullptr || *dir == 0) dir = "/tmp";
  return fmt::format("{}/ilmr-run-{}.token", dir, port);
}

PlannerLink::PlannerLink(LinkOptions opts, LiveRobot& robot)
    : opts_(std::move(opts)), robot_(robot) {
  robot_.Stack().AddObserver(this);
}

PlannerLink::~PlannerLink() {
  robot_.Stack().RemoveObserver(this);
  robot_.RemoveListener(listener_);
  for (auto& c : clients_)
    if (c->fd >= 0) close(c->fd);
  if (listen_fd_ >= 0) close(listen_fd_);
  if (!unix_path_.empty()) unlink(unix_path_.c_str());
}

std::unique_ptr<PlannerLink> PlannerLink::Open(const LinkOptions& opts, LiveRobot& robot,
                                               std::string& error) {
  std::unique_ptr<PlannerLink> link(new PlannerLink(opts, robot));
  std::optional<rpc::Address> a = rpc::ParseAddress(opts.listen, error);
  if (!a) return nullptr;
  link->listen_fd_ = rpc::Listen(*a, error);
  if (link->listen_fd_ < 0) return nullptr;
  if (a->kind == rpc::Address::Kind::kUnix) {
    link->unix_path_ = a->path;
    link->describe_ = fmt::format("listening on unix:{} (owner only)", a->path);
  } else {
    const int port = rpc::BoundPort(link->listen_fd_);
    link->tcp_ = true;
    link->token_ = tools::RandomHex(32);  // 256 bits
    std::string file = opts.token_file.empty() ? TokenFileFor(port) : opts.token_file;
    if (!WriteTokenFile(file, link->token_, error)) return nullptr;
    link->describe_ =
        fmt::format("listening on tcp:{}:{}; token in {} (call auth first)", a->host, port, file);
  }
  PlannerLink* self = link.get();
  link->listener_ = robot.AddListener([self](const Event& e) { self->OnEvent(e); });
  return link;
}

std::string PlannerLink::Describe() const {
  return describe_;
}

void PlannerLink::AddFds(std::vector<pollfd>& fds) {
  fd_begin_ = fds.size();
  fds.push_back({listen_fd_, POLLIN, 0});
  for (auto& c : clients_) {
    short ev = POLLIN;
    if (c->out.size() > c->out_sent) ev |= POLLOUT;
    fds.push_back({c->fd, ev, 0});
  }
  fd_count_ = fds.size() - fd_begin_;
}

void PlannerLink::Ready(const pollfd* fds, size_t n) {
  (void)n;
  const pollfd* mine = fds + fd_begin_;
  // Clients as they were when the poll set was made (Accept adds at the end).
  size_t polled = fd_count_ - 1;
  for (size_t i = 0; i < polled && i < clients_.size(); ++i) {
    Client& c = *clients_[i];
    short re = mine[1 + i].revents;
    if (c.closed) continue;
    if (re & (POLLIN | POLLHUP | POLLERR)) ReadFrom(c);
    if (!c.closed && (re & POLLOUT)) Flush(c);
  }
  if (mine[0].revents & POLLIN) Accept();
  Reap();
}

void PlannerLink::Accept() {
  for (;;) {
    int fd = rpc::Accept(listen_fd_);
    if (fd < 0) return;
    auto c = std::make_unique<Client>();
    c->id = next_id_++;
    c->fd = fd;
    c->authed = !tcp_;
    c->heard = Clock::now();
    c->session = tools::RandomHex(16);
    c->answered = std::make_shared<Answers>();
    if (clients_.size() >= limits::kMaxRpcClients) {
      Reply(*c, rpc::Error(nullptr, rpc::kRefused,
                           fmt::format("too many clients (at most {})", limits::kMaxRpcClients)));
      Flush(*c);
      close(fd);
      continue;
    }
    clients_.push_back(std::move(c));
  }
}

void PlannerLink::ReadFrom(Client& c) {
  char buf[65536];
  for (;;) {
    ssize_t n = recv(c.fd, buf, sizeof buf, 0);
    if (n == 0) return Drop(c, "disconnected");
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      if (errno == EINTR) continue;
      return Drop(c, "read error");
    }
    std::string_view data(buf, static_cast<size_t>(n));
    while (!data.empty() && !c.closed) {
      size_t nl = data.find('\n');
      std::string_view part = data.substr(0, nl);
      if (c.discarding) {
        if (nl != std::string_view::npos) c.discarding = false;
      } else if (c.in.size() + part.size() > limits::kMaxRpcMessageBytes) {
        c.in.clear();
        c.discarding = nl == std::string_view::npos;
        Reply(c, rpc::Error(nullptr, rpc::kTooLarge,
                            fmt::format("message longer than {} bytes; discarded",
                                        limits::kMaxRpcMessageBytes)));
      } else {
        if (c.in.empty() && nl == std::string_view::npos) c.partial_since = Clock::now();
        c.in.append(part);
        if (nl != std::string_view::npos) {
          std::string line = std::move(c.in);
          c.in.clear();
          c.heard = Clock::now();
          Handle(c, line);
        }
      }
      if (nl == std::string_view::npos) break;
      data.remove_prefix(nl + 1);
    }
    if (c.closed) return;
  }
  Flush(c);
}

void PlannerLink::OnStep(const host::RobotStack& /*stack*/) {
  const auto now = Clock::now();
  const uint64_t tick = robot_.TickCount();
  std::optional<StatusInfo> status;
  for (auto& cp : clients_) {
    Client& c = *cp;
    if (c.closed) continue;
    if (!c.in.empty() &&
        now - c.partial_since > std::chrono::milliseconds(limits::kRpcPartialMessageMs)) {
      c.in.clear();
      Reply(c, rpc::Error(nullptr, rpc::kIncomplete,
                          fmt::format("half-written message (no newline for {} ms); discarded",
                                      limits::kRpcPartialMessageMs)));
    }
    if (opts_.heartbeat_s > 0 && controller_ == c.id &&
        now - c.heard > std::chrono::duration<double>(opts_.heartbeat_s)) {
      Expire(c);
    }
    if (c.pose_every > 0 && tick >= c.next_pose) {
      c.next_pose = tick + c.pose_every;
      if (!status) status = robot_.Status();
      Reply(c, rpc::Notify("pose", PoseJson(tick, status->time, status->pose, status->speed,
                                            status->cmd_v)));
    }
    if (!c.closed) Flush(c);
  }
  Reap();
}

void PlannerLink::OnEvent(const Event& e) {
  json n;
  bool made = false;
  for (auto& c : clients_) {
    if (c->closed || !c->events) continue;
    if (!made) n = rpc::Notify("event", EventJson(e)), made = true;
    Reply(*c, n);
  }
}

void PlannerLink::Reply(Client& c, const json& msg) {
  if (c.closed) return;
  c.out += rpc::Dump(msg);
  c.out += '\n';
  if (c.out.size() - c.out_sent > limits::kMaxRpcBacklogBytes)
    Drop(c, fmt::format("it stopped reading ({} bytes unread)", c.out.size() - c.out_sent));
}

void PlannerLink::Flush(Client& c) {
  while (!c.closed && c.out_sent < c.out.size()) {
    ssize_t n = send(c.fd, c.out.data() + c.out_sent, c.out.size() - c.out_sent, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      if (errno == EINTR) continue;
      return Drop(c, "write error");
    }
    c.out_sent += static_cast<size_t>(n);
  }
  if (c.out_sent == c.out.size()) {
    c.out.clear();
    c.out_sent = 0;
  } else if (c.out_sent > (1u << 16)) {
    c.out.erase(0, c.out_sent);
    c.out_sent = 0;
  }
}

void PlannerLink::Drop(Client& c, const std::string& why) {
  if (c.closed) return;
  c.closed = true;
  if (c.authed) {
    left_.emplace_back(c.session, c.answered);
    if (left_.size() > kRememberedSessions) left_.pop_front();
  }
  close(c.fd);
  c.fd = -1;
  if (why != "disconnected") fmt::print(stderr, "ilmr-run: client {} dropped: {}\n", c.id, why);
  if (controller_ == c.id) ReleaseControl(c, why, opts_.stop_on_disconnect);
}

std::string PlannerLink::ReleaseControl(Client& c, const std::string& why, bool stop) {
  controller_ = 0;
  std::string what = "released control";
  if (stop) {
    ControlResult r = robot_.Stop();
    what +=
        r.done ? "; the robot comes to a controlled stop (`cont` resumes the task)" : "; " + r.why;
  }
  robot_.Session().Machine().EmitInput(false, fmt::format("client {} {}: {}", c.id, why, what), {});
  return why + ": " + what;
}

void PlannerLink::Expire(Client& c) {
  const std::string said = ReleaseControl(
      c, fmt::format("sent nothing for {} s (--heartbeat)", opts_.heartbeat_s), true);
  Reply(c, rpc::Notify("control", {{"control", "released"}, {"why", said}}));
}

void PlannerLink::Reap() {
  std::erase_if(clients_, [](const auto& c) { return c->closed; });
}

bool PlannerLink::TakeControl(Client& c, json& error) {
  if (controller_ == 0) controller_ = c.id;
  if (controller_ == c.id) return true;
  error = rpc::ErrorObject(rpc::kNotController,
                           fmt::format("read-only: client {} controls the robot", controller_));
  return false;
}

void PlannerLink::Handle(Client& c, std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line.find_first_not_of(" \t") == std::string_view::npos) return;
  rpc::Message msg = rpc::Decode(line, kDialect);
  // The link sends no requests: a response to it is ignored.
  if (msg.kind == rpc::Message::Kind::kResponse) return;
  if (msg.kind == rpc::Message::Kind::kInvalid) {
    if (!msg.body.is_null()) Reply(c, msg.body);
    return;
  }
  const json& id = msg.id;
  const json& params = msg.params;
  const std::string& method = msg.method;
  const bool notification = msg.kind == rpc::Message::Kind::kNotification;
  // A retry: the same id again. Only requests with an id that change state
  // are remembered (a notification has no reply to repeat).
  const bool remember = !notification && Mutating(method) && c.authed;
  std::string key, request;
  if (remember) {
    key = id.dump();
    request = json{{"method", method}, {"params", params}}.dump();
    for (const Answered& a : *c.answered) {
      if (a.id != key) continue;
      if (a.request != request) {
        return Reply(c,
                     rpc::Error(id, rpc::kInvalidRequest,
                                fmt::format("id {} was already used for another request; a retry "
                                            "repeats the request, a new request needs a new id",
                                            key)));
      }
      return Reply(c, a.reply);  // answered before: not run twice
    }
  }
  bool is_error = false;
  json result = Call(c, method, params, is_error);
  json reply;
  if (!notification) reply = is_error ? rpc::Error(id, std::move(result)) : rpc::Reply(id, result);
  if (remember) {
    c.answered->push_back({key, request, reply});
    if (c.answered->size() > kRememberedRequests) c.answered->pop_front();
  }
  if (!notification) Reply(c, reply);
  if (c.drop_after_reply) {
    Flush(c);
    return Drop(c, "failed authentication");
  }
  if (c.replay_from) {
    bool truncated = false;
    for (const Event& e : robot_.EventsFrom(*c.replay_from, truncated))
      Reply(c, rpc::Notify("event", EventJson(e)));
    c.replay_from.reset();
  }
}

namespace {

bool StringParam(const json& params, const char* key, std::string& out, json& error,
                 bool required) {
  if (!params.contains(key)) {
    if (!required) return true;
    error = rpc::ErrorObject(rpc::kInvalidParams, fmt::format("missing `{}`", key));
    return false;
  }
  if (!params[key].is_string()) {
    error = rpc::ErrorObject(rpc::kInvalidParams, fmt::format("`{}` must be a string", key));
    return false;
  }
  out = params[key].get<std::string>();
  return true;
}

}  // namespace

json PlannerLink::Call(Client& c, const std::string& method, const json& params, bool& is_error) {
  json error;
  auto fail = [&](int code, std::string message) {
    is_error = true;
    return rpc::ErrorObject(code, message);
  };
  auto failed = [&] {
    is_error = true;
    return error;
  };
  if (method == "auth") {
    std::string token;
    if (!StringParam(params, "token", token, error, true)) return failed();
    if (!tcp_) return json{{"authenticated", true}};
    if (!SameToken(token, token_)) {
      c.drop_after_reply = true;
      return fail(rpc::kNotAuthenticated, "wrong token; closing the connection");
    }
    c.authed = true;
    return json{{"authenticated", true}};
  }
  if (!c.authed)
    return fail(rpc::kNotAuthenticated,
                "authenticate first: call `auth` with the token from the token file");
  if (Mutating(method) && !TakeControl(c, error)) return failed();
  if (method == "feed") {
    std::string text;
    if (!StringParam(params, "line", text, error, true)) return failed();
    if (text.find('\n') != std::string::npos)
      return fail(rpc::kInvalidParams, "`line` is one line; send a task with `load`");
    if (text.size() > limits::kMaxLineBytes)
      return fail(rpc::kInvalidParams,
                  fmt::format("line longer than {} bytes", limits::kMaxLineBytes));
    LineResult r = robot_.Feed(text);
    json j = LineResultJson(robot_.Session(), r);
    j["tick"] = robot_.TickCount();
    return j;
  }
  if (method == "load") {
    std::string text;
    if (!StringParam(params, "text", text, error, true)) return failed();
    LineResult r = robot_.Load(text);
    json j = LineResultJson(robot_.Session(), r);
    j["tick"] = robot_.TickCount();
    return j;
  }
  if (method == "stop" || method == "cont" || method == "break" || method == "reset") {
    std::string name;
    if (method == "break" && !StringParam(params, "name", name, error, false)) return failed();
    ControlResult r = method == "stop"    ? robot_.Stop()
                      : method == "cont"  ? robot_.Cont()
                      : method == "reset" ? robot_.Reset()
                                          : robot_.Break(name);
    if (!r.done) return fail(rpc::kRefused, r.why);
    return json{{"done", true}, {"tick", robot_.TickCount()}};
  }
  if (method == "status") {
    json j = StatusJson(robot_.Status());
    j["control"] = controller_ == 0 ? "free" : controller_ == c.id ? "you" : "other";
    j["client"] = c.id;
    j["session"] = c.session;
    return j;
  }
  if (method == "resume") {
    std::string session;
    if (!StringParam(params, "session", session, error, true)) return failed();
    auto it =
        std::find_if(left_.begin(), left_.end(), [&](const auto& l) { return l.first == session; });
    if (it == left_.end()) {
      return fail(rpc::kUnknownSession,
                  "unknown session (ilmr-run restarted, or it left too long ago): its requests "
                  "cannot be matched; ask `status` and `variables` what the robot is doing");
    }
    c.session = it->first;
    c.answered = it->second;
    left_.erase(it);
    return json{{"session", c.session}, {"remembered", c.answered->size()}};
  }
  if (method == "variables") return json{{"variables", VariablesJson(robot_.Variables())}};
  if (method == "subscribe") {
    const uint64_t now = robot_.TickCount();
    uint64_t from = now;
    if (params.contains("from_tick")) {
      if (!params["from_tick"].is_number_unsigned())
        return fail(rpc::kInvalidParams, "`from_tick` must be a tick number (>= 0)");
      from = params["from_tick"].get<uint64_t>();
    }
    c.events = true;
    if (params.contains("events")) {
      // Checked before it is read: a get of another type throws, and no
      // planner's message may end the robot's host (it did, BAD-INPUTS P-05).
      if (!params["events"].is_boolean())
        return fail(rpc::kInvalidParams, "`events` must be true or false");
      c.events = params["events"].get<bool>();
    }
    double pose_every = 0.1;
    if (params.contains("pose_every")) {
      if (!params["pose_every"].is_number() || params["pose_every"].get<double>() < 0)
        return fail(rpc::kInvalidParams, "`pose_every` is seconds (>= 0; 0: no pose)");
      pose_every = params["pose_every"].get<double>();
    }
    c.pose_every = pose_every > 0 ? std::max<uint64_t>(
                                        1, static_cast<uint64_t>(pose_every / robot_.Dt() + 0.5))
                                  : 0;
    c.next_pose = now;
    bool truncated = false;
    size_t replayed = 0;
    if (c.events) {
      replayed = robot_.EventsFrom(from, truncated).size();
      c.replay_from = from;  // sent after this reply, before any newer event
    }
    return json{{"tick", now}, {"replayed", replayed}, {"truncated", truncated}};
  }
  if (method == "unsubscribe") {
    c.events = false;
    c.pose_every = 0;
    return json{{"done", true}};
  }
  return fail(rpc::kMethodNotFound, fmt::format("no method `{}`", method));
}

}  // namespace ilmr::live
