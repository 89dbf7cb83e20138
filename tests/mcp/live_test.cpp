// ilmr-mcp's live sessions through the tools (tools/mcp/live.h): the robot
// drives in real time while lines are fed; the checker refuses before
// anything runs; the HAL's run-time refusals; stop / cont / break; the
// controlled stop on silence and on disconnect; the session limit.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "tools/mcp/limits.h"
#include "tools/mcp/server.h"

namespace ilmr::mcp {
namespace {

using namespace std::chrono_literals;

class Live : public ::testing::Test {
 protected:
  explicit Live(double silence = 30, double max_time = 3600) : server_(Options(silence, max_time)) {
    conn_.id = "client-a";
    Handle(conn_, "initialize", {{"protocolVersion", "2025-06-18"}});
  }
  static ServerOptions Options(double silence, double max_time) {
    ServerOptions o;
    o.data_dir = ILMR_SOURCE_DIR;
    o.live.silence_timeout = silence;
    o.live.max_session_time = max_time;
    return o;
  }
  json Handle(Connection& c, const std::string& method, json params) {
    return server_
        .Handle(c, {{"jsonrpc", "2.0"}, {"id", ++id_}, {"method", method}, {"params", params}})
        .value_or(json());
  }
  json Call(const std::string& tool, json args, Connection* c = nullptr) {
    json r = Handle(c ? *c : conn_, "tools/call", {{"name", tool}, {"arguments", args}});
    return r.value("result", json::object());
  }
  json Ok(const std::string& tool, json args, Connection* c = nullptr) {
    json r = Call(tool, args, c);
    EXPECT_EQ(r.value("isError", true), false) << tool << ": " << r.dump();
    return r.value("structuredContent", json::object());
  }
  std::string Err(const std::string& tool, json args) {
    json r = Call(tool, args);
    EXPECT_EQ(r.value("isError", false), true) << r.dump();
    return r["content"][0].value("text", "");
  }
  std::string Start(json args = json::object()) {
    json r = Ok("start_session", args);
    return r.value("session", "");
  }
  json Status(const std::string& s) { return Ok("status", {{"session", s}})["status"]; }
  // Waits (bounded) until `pred(status)` holds.
  bool WaitFor(const std::string& s, const std::function<bool(const json&)>& pred,
               std::chrono::milliseconds limit = 8000ms) {
    auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until) {
      if (pred(Status(s))) return true;
      std::this_thread::sleep_for(20ms);
    }
    return false;
  }
  static bool HasEvent(const json& events, const std::string& name,
                       const std::string& detail = "") {
    for (const json& e : events)
      if (e.value("event", "") == name &&
          (detail.empty() || e.value("detail", "").find(detail) != std::string::npos))
        return true;
    return false;
  }
  Server server_;
  Connection conn_;
  int id_ = 0;
};

TEST_F(Live, FedLinesDriveTheRobotWhileItRuns) {
  const std::string s = Start({{"robot", "moro"}, {"world", "open"}});
  ASSERT_FALSE(s.empty());
  json fed = Ok("feed", {{"session", s}, {"lines", {"speed(0.5)", "g = goahead(2)"}}});
  ASSERT_EQ(fed["results"].size(), 2u);
  EXPECT_EQ(fed["results"][0]["status"], "accepted");
  EXPECT_EQ(fed["results"][1]["commands"][0]["name"], "goahead");
  EXPECT_TRUE(WaitFor(s, [](const json& st) { return st["pose"]["x"].get<double>() > 0.2; }));
  // A line fed while the robot drives joins the running task.
  json more = Ok("feed", {{"session", s}, {"line", "t = turn(d=90,c=0.5)"}});
  EXPECT_EQ(more["results"][0]["status"], "accepted");
  json events = json::array();
  EXPECT_TRUE(WaitFor(
      s,
      [&](const json& st) {
        return st["queued"] == 0 && st["movement"].is_object() && st["movement"]["name"] == "turn";
      },
      10000ms));
  json end = Ok("end_session", {{"session", s}});
  EXPECT_TRUE(end["at_rest"]);
  EXPECT_EQ(server_.Live().Count(), 0u);
}

TEST_F(Live, ATaskThatFailsTheCheckerIsRefusedAndNothingStarts) {
  std::string why = Err("start_session", {{"task", "speed(0.3)\ngoahed(2)\n"}});
  EXPECT_NE(why.find("refused"), std::string::npos);
  EXPECT_NE(why.find("[CheckUnknownCommand]"), std::string::npos);
  EXPECT_EQ(server_.Live().Count(), 0u);
  // A line that fails it is rejected with its diagnostics and adds nothing.
  const std::string s = Start();
  json r = Ok("feed", {{"session", s}, {"line", "speed(5)"}});
  EXPECT_EQ(r["results"][0]["status"], "rejected");
  EXPECT_EQ(r["results"][0]["diagnostics"][0]["id"], "CheckSpeedAboveMax");
  EXPECT_TRUE(r["results"][0]["commands"].empty());
  // A whole task through `text` is checked as one.
  json t = Ok("feed", {{"session", s}, {"text", "x = 1\nwait(y)\n"}});
  EXPECT_EQ(t["results"][0]["status"], "rejected");
}

TEST_F(Live, WhatRunsGoesThroughTheHalsRefusals) {
  const std::string s = Start();
  // The checker cannot see a speed from a variable; the HAL refuses it.
  Ok("feed", {{"session", s}, {"lines", {"x = 5", "v = speed(x)"}}});
  json events = json::array();
  auto until = std::chrono::steady_clock::now() + 5s;
  while (std::chrono::steady_clock::now() < until &&
         !HasEvent(events, "command_note", "[RunSpeedAboveMax]")) {
    const json r = Ok("status", {{"session", s}});
    for (const json& e : r["events"]) events.push_back(e);
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_TRUE(HasEvent(events, "command_note", "[RunSpeedAboveMax]")) << events.dump();
  EXPECT_LT(std::abs(Status(s)["pose"]["v"].get<double>()), 1e-6);
}

TEST_F(Live, StopHaltsTheRobotAndContResumesIt) {
  const std::string s = Start();
  Ok("feed", {{"session", s}, {"lines", {"speed(0.5)", "g = goahead(5)"}}});
  ASSERT_TRUE(WaitFor(s, [](const json& st) { return st["pose"]["v"].get<double>() > 0.3; }));
  json stop = Ok("stop", {{"session", s}});
  EXPECT_TRUE(stop["done"]);
  ASSERT_TRUE(WaitFor(s, [](const json& st) {
    return st["stopped"] == true && std::abs(st["pose"]["v"].get<double>()) < 1e-3;
  }));
  const double x = Status(s)["pose"]["x"];
  std::this_thread::sleep_for(300ms);
  EXPECT_NEAR(Status(s)["pose"]["x"].get<double>(), x, 1e-6);  // it stays put
  EXPECT_TRUE(Ok("cont", {{"session", s}})["done"]);
  EXPECT_TRUE(WaitFor(s, [&](const json& st) { return st["pose"]["x"].get<double>() > x + 0.1; }));
  // break(goahead) ends the movement.
  EXPECT_TRUE(Ok("break", {{"session", s}, {"name", "goahead"}})["done"]);
  EXPECT_TRUE(WaitFor(s, [](const json& st) { return st["commands"].empty(); }));
}

TEST_F(Live, ControlIsRefusedDuringAPriorityBlock) {
  const std::string s = Start();
  Ok("feed", {{"session", s}, {"text", "priority = highest\nwait(3)\n"}});
  ASSERT_TRUE(WaitFor(s, [](const json& st) { return st["accepts_input"] == false; }));
  json r = Ok("stop", {{"session", s}});
  EXPECT_FALSE(r["done"]);
  EXPECT_NE(r["why"].get<std::string>().find("priority"), std::string::npos);
  json line = Ok("feed", {{"session", s}, {"line", "speed(0.2)"}});
  EXPECT_EQ(line["results"][0]["diagnostics"][0]["id"], "RunInputRefused");
}

TEST_F(Live, SessionsBelongToTheirClient) {
  const std::string s = Start();
  Connection other;
  other.id = "client-b";
  Handle(other, "initialize", {{"protocolVersion", "2025-06-18"}});
  json r = Call("status", {{"session", s}}, &other);
  EXPECT_EQ(r.value("isError", false), true);
  EXPECT_NE(Err("status", {{"session", "s99-nope"}}).find("no live session"), std::string::npos);
}

TEST_F(Live, TheNumberOfSessionsIsLimited) {
  std::vector<std::string> open;
  for (size_t i = 0; i < limits::kMaxMcpLiveSessions; ++i) open.push_back(Start());
  EXPECT_NE(Err("start_session", json::object()).find("kMaxMcpLiveSessions"), std::string::npos);
  Ok("end_session", {{"session", open.back()}});
  EXPECT_FALSE(Start().empty());
}

TEST_F(Live, ADisconnectedClientsRobotStopsAndItsSessionsEnd) {
  const std::string s = Start();
  Ok("feed", {{"session", s}, {"lines", {"speed(0.5)", "g = goahead(5)"}}});
  ASSERT_TRUE(WaitFor(s, [](const json& st) { return st["pose"]["v"].get<double>() > 0.3; }));
  Connection other;
  other.id = "client-b";
  Handle(other, "initialize", {{"protocolVersion", "2025-06-18"}});
  Ok("start_session", json::object(), &other);
  ASSERT_EQ(server_.Live().Count(), 2u);
  server_.Disconnected(conn_);
  EXPECT_EQ(server_.Live().Count(), 1u);  // only the other client's remains
  EXPECT_NE(Err("status", {{"session", s}}).find("no live session"), std::string::npos);
}

class Silence : public Live {
 protected:
  Silence() : Live(0.3) {}
};

TEST_F(Silence, ASilentAgentsRobotIsBroughtToAControlledStop) {
  const std::string s = Start();
  Ok("feed", {{"session", s}, {"lines", {"speed(0.5)", "g = goahead(5)"}}});
  // Keep calling: no stop while the agent talks.
  for (int i = 0; i < 10; ++i) {
    std::this_thread::sleep_for(100ms);
    EXPECT_FALSE(Status(s)["stopped"]);
  }
  EXPECT_GT(Status(s)["pose"]["v"].get<double>(), 0.3);
  std::this_thread::sleep_for(1500ms);  // silent past the 0.3 s timeout
  json r = Ok("status", {{"session", s}});
  EXPECT_TRUE(r["status"]["stopped"]);
  EXPECT_LT(std::abs(r["status"]["pose"]["v"].get<double>()), 1e-3);  // decelerated to rest
  ASSERT_EQ(r["notes"].size(), 1u);
  EXPECT_NE(r["notes"][0].get<std::string>().find("silence timeout"), std::string::npos);
  EXPECT_TRUE(HasEvent(r["events"], "stop"));
}

class TimeLimit : public Live {
 protected:
  TimeLimit() : Live(30, 0.5) {}
};

TEST_F(TimeLimit, ASessionPastItsRobotTimeIsStoppedAndEnded) {
  const std::string s = Start();
  Ok("feed", {{"session", s}, {"lines", {"speed(0.5)", "g = goahead(5)"}}});
  std::this_thread::sleep_for(1500ms);  // 0.5 s of robot time is the limit here
  EXPECT_EQ(server_.Live().Count(), 0u);
  const std::string why = Err("status", {{"session", s}});
  EXPECT_NE(why.find("has ended"), std::string::npos) << why;
  EXPECT_NE(why.find("kMaxMcpSessionTime"), std::string::npos) << why;
  EXPECT_EQ(why.find("NOT come to rest"), std::string::npos) << why;
}

}  // namespace
}  // namespace ilmr::mcp
