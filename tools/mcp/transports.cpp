// ilmr-mcp's transports (transports.h): stdio and Streamable HTTP.
#include "tools/mcp/transports.h"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <httplib.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <map>
#include <ostream>
#include <thread>

#include "tools/mcp/limits.h"

namespace ilmr::mcp {
namespace {

sigset_t StopSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

bool WriteAll(int fd, std::string_view s) {
  while (!s.empty()) {
    ssize_t n = write(fd, s.data(), s.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    s.remove_prefix(static_cast<size_t>(n));
  }
  return true;
}

// Waits for SIGINT/SIGTERM (blocked everywhere by BlockStopSignals) on its
// own thread and calls `on_stop` once.
class SignalWatcher {
 public:
  explicit SignalWatcher(std::function<void()> on_stop) {
    thread_ = std::thread([this, on_stop = std::move(on_stop)] {
      sigset_t set = StopSignals();
      int sig = 0;
      sigwait(&set, &sig);
      if (!done_) on_stop();
    });
  }
  ~SignalWatcher() {
    done_ = true;
    pthread_kill(thread_.native_handle(), SIGTERM);  // wakes sigwait
    thread_.join();
  }

 private:
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace

void BlockStopSignals() {
  sigset_t set = StopSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  signal(SIGPIPE, SIG_IGN);
}

// ---- stdio ------------------------------------------------------------------

int ServeStdio(Server& server, std::ostream& log) {
  int wake[2];
  if (pipe(wake) != 0) return 2;
  std::atomic<bool> stopped{false};
  SignalWatcher watcher([&] {
    stopped = true;
    (void)!write(wake[1], "x", 1);
  });
  Connection conn;
  conn.id = "stdio";
  std::string buf;
  bool discarding = false;  // skipping the rest of an oversized line
  size_t discarded = 0;
  char chunk[65536];
  auto answer = [&](const std::optional<json>& reply) {
    if (reply) return WriteAll(1, reply->dump() + "\n");
    return true;
  };
  bool ok = true;
  while (ok && !stopped) {
    pollfd fds[2] = {{0, POLLIN, 0}, {wake[0], POLLIN, 0}};
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (fds[1].revents) break;
    ssize_t n = read(0, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // end of input: the client has gone
    std::string_view data(chunk, static_cast<size_t>(n));
    while (!data.empty() && ok) {
      size_t nl = data.find('\n');
      std::string_view piece = data.substr(0, nl);
      if (discarding) {
        discarded += piece.size();
      } else {
        buf.append(piece);
        if (buf.size() > limits::kMaxMcpMessageBytes) {
          discarding = true;
          discarded = buf.size();
          buf.clear();
          buf.shrink_to_fit();
        }
      }
      if (nl == std::string_view::npos) break;
      data.remove_prefix(nl + 1);
      if (discarding) {
        ok = answer(rpc::Error(nullptr, rpc::kTooLarge,
                               fmt::format("message of {} bytes skipped; the limit is {} "
                                           "(limits::kMaxMcpMessageBytes)",
                                           discarded, limits::kMaxMcpMessageBytes)));
        discarding = false;
        discarded = 0;
        continue;
      }
      std::string line = std::move(buf);
      buf.clear();
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.find_first_not_of(" \t") == std::string::npos) continue;
      ok = answer(server.HandleText(conn, line));
    }
  }
  log << (stopped ? "ilmr-mcp: stop signal" : "ilmr-mcp: the client closed stdin")
      << "; live sessions brought to a controlled stop\n";
  server.Disconnected(conn);
  close(wake[0]);
  close(wake[1]);
  return 0;
}

// ---- Streamable HTTP ------------------------------------------------------

bool IsLoopbackHost(const std::string& host) {
  if (host == "localhost" || host == "::1" || host == "[::1]") return true;
  in_addr a{};
  return inet_pton(AF_INET, host.c_str(), &a) == 1 && (ntohl(a.s_addr) >> 24) == 127;
}

bool IsLoopbackOrigin(const std::string& origin) {
  std::string rest;
  if (origin.rfind("http://", 0) == 0)
    rest = origin.substr(7);
  else if (origin.rfind("https://", 0) == 0)
    rest = origin.substr(8);
  else
    return false;
  if (!rest.empty() && rest.back() == '/') rest.pop_back();
  std::string host = rest;
  if (!host.empty() && host.front() == '[') {
    size_t close = host.find(']');
    if (close == std::string::npos) return false;
    if (close + 1 < host.size() && host[close + 1] != ':') return false;
    host = host.substr(0, close + 1);
  } else if (size_t colon = host.find(':'); colon != std::string::npos) {
    const std::string port = host.substr(colon + 1);
    if (port.empty() || port.find_first_not_of("0123456789") != std::string::npos) return false;
    host = host.substr(0, colon);
  }
  if (host.find('/') != std::string::npos || host.find('@') != std::string::npos) return false;
  return IsLoopbackHost(host);
}

bool ParseHttpAddress(const std::string& text, HttpOptions& out, std::string& error) {
  size_t colon = text.rfind(':');
  if (colon == std::string::npos)
    return error = fmt::format("`{}`: expected HOST:PORT (e.g. 127.0.0.1:8765)", text), false;
  std::string host = text.substr(0, colon), port = text.substr(colon + 1);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  if (host.empty()) host = "127.0.0.1";
  if (!IsLoopbackHost(host))
    return error = fmt::format(
               "`{}` is not a loopback address; ilmr-mcp serves HTTP on "
               "127.0.0.1, ::1 or localhost only (the MCP transport's advice "
               "for local servers)",
               host),
           false;
  if (port.empty() || port.size() > 5 ||
      port.find_first_not_of("0123456789") != std::string::npos || std::stoi(port) > 65535)
    return error = fmt::format("`{}` is not a port (0…65535)", port), false;
  out.host = host == "localhost" ? "127.0.0.1" : host;
  out.port = std::stoi(port);
  return true;
}

namespace {

struct HttpClient {
  std::mutex mu;  // one request of a session at a time
  Connection conn;
  // When the last request came (read by the janitor without `mu`).
  std::atomic<Clock::rep> last_seen{Clock::now().time_since_epoch().count()};
  double IdleSeconds() const {
    return std::chrono::duration<double>(Clock::now().time_since_epoch() -
                                         Clock::duration(last_seen.load()))
        .count();
  }
};

void JsonReply(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

}  // namespace

int ServeHttp(Server& server, const HttpOptions& opts, std::ostream& log) {
  httplib::Server http;
  std::mutex mu;
  std::map<std::string, std::shared_ptr<HttpClient>> clients;
  std::atomic<bool> quit{false};

  auto end_client = [&](const std::shared_ptr<HttpClient>& c) {
    std::lock_guard<std::mutex> lock(c->mu);
    server.Disconnected(c->conn);
  };

  http.set_payload_max_length(limits::kMaxMcpMessageBytes);
  http.set_keep_alive_timeout(5);
  // Every request: a loopback Origin only (DNS rebinding), a protocol
  // version this server speaks.
  http.set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    if (req.has_header("Origin") && !IsLoopbackOrigin(req.get_header_value("Origin"))) {
      JsonReply(res, 403,
                rpc::Error(nullptr, rpc::kInvalidRequest,
                           fmt::format("Origin `{}` refused: ilmr-mcp serves local clients only",
                                       req.get_header_value("Origin"))));
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.has_header("MCP-Protocol-Version")) {
      const std::string v = req.get_header_value("MCP-Protocol-Version");
      bool known = false;
      for (std::string_view k : kProtocolVersions) known = known || v == k;
      if (!known) {
        JsonReply(res, 400,
                  rpc::Error(nullptr, rpc::kInvalidRequest,
                             fmt::format("unsupported MCP-Protocol-Version `{}`", v)));
        return httplib::Server::HandlerResponse::Handled;
      }
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });

  http.Post("/mcp", [&](const httplib::Request& req, httplib::Response& res) {
    const std::string type = req.get_header_value("Content-Type");
    if (type.find("application/json") == std::string::npos) {
      JsonReply(res, 415,
                rpc::Error(nullptr, rpc::kInvalidRequest, "Content-Type must be application/json"));
      return;
    }
    json msg = json::parse(req.body, nullptr, false);
    if (msg.is_discarded()) {
      JsonReply(res, 400, rpc::ParseError(kDialect));
      return;
    }
    std::shared_ptr<HttpClient> client;
    const bool is_initialize = msg.is_object() && msg.value("method", json()) == "initialize";
    const std::string sid = req.get_header_value("Mcp-Session-Id");
    if (is_initialize && sid.empty()) {
      std::unique_lock<std::mutex> lock(mu);
      if (clients.size() >= limits::kMaxMcpClients) {
        // Full: the least recently used session that drives no robot ends
        // (clients that never DELETE their session must not lock others
        // out); when every one drives a robot, the new one is refused.
        auto lru = clients.end();
        for (auto it = clients.begin(); it != clients.end(); ++it)
          if (server.Live().CountOf(it->first) == 0 &&
              (lru == clients.end() ||
               it->second->last_seen.load() < lru->second->last_seen.load()))
            lru = it;
        if (lru != clients.end()) {
          auto evicted = lru->second;
          clients.erase(lru);
          lock.unlock();
          end_client(evicted);
          lock.lock();
        }
      }
      if (clients.size() >= limits::kMaxMcpClients) {
        JsonReply(res, 503,
                  rpc::Error(msg.value("id", json()), rpc::kInvalidRequest,
                             fmt::format("{} MCP sessions are open and each drives a robot, "
                                         "the limit (limits::kMaxMcpClients); DELETE one first",
                                         clients.size())));
        return;
      }
      client = std::make_shared<HttpClient>();
      client->conn.id = RandomHex(16);
    } else {
      if (sid.empty()) {
        JsonReply(res, 400,
                  rpc::Error(nullptr, rpc::kInvalidRequest,
                             "no Mcp-Session-Id header: send `initialize` first"));
        return;
      }
      std::lock_guard<std::mutex> lock(mu);
      auto it = clients.find(sid);
      if (it == clients.end()) {
        JsonReply(res, 404,
                  rpc::Error(nullptr, rpc::kInvalidRequest,
                             "unknown or ended session: initialize a new one"));
        return;
      }
      client = it->second;
    }
    std::optional<json> reply;
    {
      std::lock_guard<std::mutex> lock(client->mu);
      client->last_seen = Clock::now().time_since_epoch().count();
      reply = server.Handle(client->conn, msg);
    }
    if (is_initialize && sid.empty()) {
      if (reply && reply->contains("result")) {
        std::lock_guard<std::mutex> lock(mu);
        clients[client->conn.id] = client;
        res.set_header("Mcp-Session-Id", client->conn.id);
      }
    } else {
      res.set_header("Mcp-Session-Id", sid);
    }
    if (!reply) {
      res.status = 202;
      return;
    }
    JsonReply(res, 200, *reply);
  });
  http.Get("/mcp", [](const httplib::Request&, httplib::Response& res) {
    res.set_header("Allow", "POST, DELETE");
    JsonReply(res, 405,
              rpc::Error(nullptr, rpc::kInvalidRequest,
                         "ilmr-mcp offers no server-to-client stream; POST requests to /mcp"));
  });
  http.Delete("/mcp", [&](const httplib::Request& req, httplib::Response& res) {
    const std::string sid = req.get_header_value("Mcp-Session-Id");
    std::shared_ptr<HttpClient> client;
    {
      std::lock_guard<std::mutex> lock(mu);
      auto it = clients.find(sid);
      if (it != clients.end()) {
        client = it->second;
        clients.erase(it);
      }
    }
    if (!client) {
      JsonReply(res, sid.empty() ? 400 : 404,
                rpc::Error(nullptr, rpc::kInvalidRequest, "no such session"));
      return;
    }
    end_client(client);
    res.status = 200;
  });

  int port = opts.port;
  if (port == 0) {
    port = http.bind_to_any_port(opts.host);
    if (port < 0) {
      log << fmt::format("ilmr-mcp: cannot listen on {}: {}\n", opts.host, strerror(errno));
      return 2;
    }
  } else if (!http.bind_to_port(opts.host, port)) {
    log << fmt::format("ilmr-mcp: cannot listen on {}:{}: {}\n", opts.host, port, strerror(errno));
    return 2;
  }
  const std::string shown =
      opts.host.find(':') != std::string::npos ? "[" + opts.host + "]" : opts.host;
  log << fmt::format("ilmr-mcp: listening on http://{}:{}/mcp\n", shown, port) << std::flush;

  SignalWatcher watcher([&] {
    quit = true;
    http.stop();
  });
  // Sessions silent past the idle timeout end (their robots stop).
  std::thread janitor([&] {
    while (!quit) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      std::vector<std::shared_ptr<HttpClient>> expired;
      {
        std::lock_guard<std::mutex> lock(mu);
        for (auto it = clients.begin(); it != clients.end();) {
          if (it->second->IdleSeconds() > opts.idle_timeout) {
            expired.push_back(it->second);
            it = clients.erase(it);
          } else {
            ++it;
          }
        }
      }
      for (auto& c : expired) {
        log << "ilmr-mcp: an MCP session was idle past the timeout; ended\n";
        end_client(c);
      }
    }
  });
  http.listen_after_bind();
  quit = true;
  janitor.join();
  for (auto& [id, c] : clients) end_client(c);
  log << "ilmr-mcp: stopped; live sessions brought to a controlled stop\n";
  return 0;
}

}  // namespace ilmr::mcp
