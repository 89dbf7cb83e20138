// ilmr-mcp's protocol core in process (tools/mcp/server.h): the lifecycle,
// every tool, resource and the prompt, argument checking, malformed
// messages, the limits of tools/mcp/limits.h.
#include "tools/mcp/server.h"

#include <gtest/gtest.h>

#include <regex>

#include "grammar/catalog_reference.h"
#include "grammar/diagnostic_help.h"
#include "grammar/result.h"
#include "model/robot_model.h"
#include "simulator/world.h"
#include "tools/mcp/limits.h"

namespace ilmr::mcp {
namespace {

class Mcp : public ::testing::Test {
 protected:
  Mcp() : server_(Options()) { conn_.id = "test"; }
  static ServerOptions Options() {
    ServerOptions o;
    o.data_dir = ILMR_SOURCE_DIR;
    return o;
  }
  json Request(const std::string& method, json params = json::object()) {
    json msg{{"jsonrpc", "2.0"}, {"id", ++id_}, {"method", method}, {"params", params}};
    auto r = server_.Handle(conn_, msg);
    EXPECT_TRUE(r.has_value()) << method;
    return r.value_or(json());
  }
  void Init() {
    json r = Request("initialize", {{"protocolVersion", "2025-06-18"},
                                    {"capabilities", json::object()},
                                    {"clientInfo", {{"name", "gtest"}, {"version", "1"}}}});
    ASSERT_TRUE(r.contains("result")) << r.dump();
  }
  // tools/call; the result object.
  json Call(const std::string& tool, json args) {
    json r = Request("tools/call", {{"name", tool}, {"arguments", args}});
    EXPECT_TRUE(r.contains("result")) << r.dump();
    return r.value("result", json::object());
  }
  // A successful call's structured content, checked against the output schema.
  json Ok(const std::string& tool, json args) {
    json r = Call(tool, args);
    EXPECT_EQ(r.value("isError", true), false) << r.dump();
    json sc = r.value("structuredContent", json::object());
    for (const Tool& t : server_.Tools())
      if (t.name == tool) {
        EXPECT_EQ(SchemaViolation(t.output_schema, sc, "result"), "") << sc.dump();
      }
    return sc;
  }
  // A tool error's text.
  std::string Err(const std::string& tool, json args) {
    json r = Call(tool, args);
    EXPECT_EQ(r.value("isError", false), true) << r.dump();
    return r["content"][0].value("text", "");
  }
  Server server_;
  Connection conn_;
  int id_ = 0;
};

std::string Slurp(const std::string& rel) {
  auto t = ReadFile(std::string(ILMR_SOURCE_DIR) + "/" + rel);
  EXPECT_TRUE(t) << rel;
  return t ? *t : std::string();
}

// ---- lifecycle and malformed messages -------------------------------------

TEST_F(Mcp, InitializeNegotiatesTheProtocolVersion) {
  json r =
      Request("initialize", {{"protocolVersion", "2025-06-18"}, {"capabilities", json::object()}});
  EXPECT_EQ(r["result"]["protocolVersion"], "2025-06-18");
  EXPECT_EQ(r["result"]["serverInfo"]["name"], "ilmr-mcp");
  EXPECT_TRUE(r["result"]["capabilities"].contains("tools"));
  EXPECT_TRUE(r["result"]["capabilities"].contains("resources"));
  EXPECT_TRUE(r["result"]["capabilities"].contains("prompts"));
  Connection other;
  json v = server_
               .Handle(other, {{"jsonrpc", "2.0"},
                               {"id", 1},
                               {"method", "initialize"},
                               {"params", {{"protocolVersion", "1999-01-01"}}}})
               .value();
  EXPECT_EQ(v["result"]["protocolVersion"], std::string(kProtocolVersions[0]));
}

TEST_F(Mcp, RequestsBeforeInitializeAreRefused) {
  json r = Request("tools/list");
  EXPECT_EQ(r["error"]["code"], rpc::kNotInitialized);
  EXPECT_EQ(Request("ping")["result"], json::object());  // ping is always allowed
}

TEST_F(Mcp, MalformedMessagesGetErrorsNeverCrash) {
  Init();
  auto code = [&](std::string_view text) {
    auto r = server_.HandleText(conn_, text);
    return r ? r->value("error", json::object()).value("code", 0) : 1;
  };
  EXPECT_EQ(code("{not json"), rpc::kParseError);
  EXPECT_EQ(code("[1,2]"), rpc::kInvalidRequest);  // batches: not in 2025-06-18
  EXPECT_EQ(code("42"), rpc::kInvalidRequest);
  EXPECT_EQ(code(R"({"jsonrpc":"1.0","id":1,"method":"ping"})"), rpc::kInvalidRequest);
  // A `jsonrpc` of another type ended the process (fuzz target mcp).
  EXPECT_EQ(code(R"({"jsonrpc":3,"id":1,"method":"ping"})"), rpc::kInvalidRequest);
  EXPECT_EQ(code(R"({"jsonrpc":"2.0","id":{"a":1},"method":"ping"})"), rpc::kInvalidRequest);
  EXPECT_EQ(code(R"({"jsonrpc":"2.0","id":1})"), rpc::kInvalidRequest);
  EXPECT_EQ(code(R"({"jsonrpc":"2.0","id":1,"method":7})"), rpc::kInvalidRequest);
  EXPECT_EQ(code(R"({"jsonrpc":"2.0","id":1,"method":"nope"})"), rpc::kMethodNotFound);
  EXPECT_EQ(code(R"({"jsonrpc":"2.0","id":1,"method":"tools/call","params":[1]})"),
            rpc::kInvalidParams);
  EXPECT_EQ(code(R"({"jsonrpc":"2.0","id":1,"method":"tools/call","params":{}})"),
            rpc::kInvalidParams);
  EXPECT_EQ(code(R"({"jsonrpc":"2.0","id":1,"method":"tools/call","params":{"name":"nope"}})"),
            rpc::kInvalidParams);
  // Notifications and responses get no answer.
  EXPECT_FALSE(
      server_.HandleText(conn_, R"({"jsonrpc":"2.0","method":"notifications/initialized"})"));
  EXPECT_FALSE(server_.HandleText(conn_, R"({"jsonrpc":"2.0","id":9,"result":{}})"));
  // One byte over the message limit: an error, not a parse.
  std::string big(limits::kMaxMcpMessageBytes + 1, ' ');
  EXPECT_EQ(code(big), rpc::kTooLarge);
}

// ---- tools -----------------------------------------------------------------

TEST_F(Mcp, EveryToolHasInputAndOutputSchemas) {
  Init();
  json r = Request("tools/list");
  std::vector<std::string> names;
  for (const json& t : r["result"]["tools"]) {
    names.push_back(t["name"]);
    EXPECT_EQ(t["inputSchema"]["type"], "object") << t["name"];
    EXPECT_EQ(t["outputSchema"]["type"], "object") << t["name"];
    EXPECT_FALSE(t.value("description", "").empty()) << t["name"];
  }
  EXPECT_EQ(names, (std::vector<std::string>{"check_task", "explain_diagnostic", "simulate_task",
                                             "start_session", "feed", "status", "stop", "cont",
                                             "reset", "break", "end_session"}));
}

TEST_F(Mcp, CheckTaskGivesEveryMistakeWithIdRangeAndFixit) {
  Init();
  json r = Ok("check_task", {{"text", "speed(5)\ngoahed(1)\n"}, {"robot", "moro"}});
  EXPECT_FALSE(r["ok"]);
  EXPECT_EQ(r["errors"], 2);
  ASSERT_EQ(r["diagnostics"].size(), 2u);
  const json& speed = r["diagnostics"][0];
  EXPECT_EQ(speed["id"], "CheckSpeedAboveMax");
  EXPECT_EQ(speed["line"], 1);
  EXPECT_EQ(speed["col"], 7);
  EXPECT_EQ(speed["fixit"]["replacement"], "0.8");
  EXPECT_EQ(speed["fixit"]["fixed_line"], "speed(0.8)");
  const json& name = r["diagnostics"][1];
  EXPECT_EQ(name["id"], "CheckUnknownCommand");
  EXPECT_EQ(name["line"], 2);
  EXPECT_EQ(name["fixit"]["fixed_line"], "goahead(1)");
  // The fixed task checks.
  EXPECT_TRUE(Ok("check_task", {{"text", "speed(0.8)\ngoahead(1)\n"}})["ok"]);
}

TEST_F(Mcp, CheckTaskUsesTheRobotsRanges) {
  Init();
  // 0.9 m/s: above moro's 0.8, so the robot argument matters.
  const std::string task = "speed(0.9)\n";
  EXPECT_FALSE(Ok("check_task", {{"text", task}, {"robot", "moro"}})["ok"]);
  SourceManager sm;
  DiagnosticEngine diags;
  auto wp = LoadRobotModel("workpartner", sm, diags);
  ASSERT_TRUE(wp);
  EXPECT_EQ(Ok("check_task", {{"text", task}, {"robot", "workpartner"}})["ok"],
            wp->max_speed >= 0.9);
  // The task's own comment picks a bundled robot; a file path is not read.
  EXPECT_EQ(Ok("check_task", {{"text", "// robot: workpartner\n" + task}})["robot"], "workpartner");
  json r = Ok("check_task", {{"text", "// robot: /etc/passwd\n" + task}});
  EXPECT_EQ(r["robot"], "moro");
  ASSERT_EQ(r["notes"].size(), 1u);
  EXPECT_NE(r["notes"][0].get<std::string>().find("not a bundled robot"), std::string::npos);
}

TEST_F(Mcp, ArgumentsAreCheckedAgainstTheInputSchema) {
  Init();
  EXPECT_NE(Err("check_task", json::object()).find("`text` is required"), std::string::npos);
  EXPECT_NE(Err("check_task", {{"text", 5}}).find("expected \"string\""), std::string::npos);
  EXPECT_NE(Err("check_task", {{"text", "x"}, {"robot", "r2d2"}}).find("not one of"),
            std::string::npos);
  EXPECT_NE(Err("check_task", {{"text", "x"}, {"speed", 1}}).find("`speed` is not a parameter"),
            std::string::npos);
  EXPECT_NE(Err("simulate_task", {{"text", "x"}, {"seed", -1}}).find("below the minimum"),
            std::string::npos);
  EXPECT_NE(Err("simulate_task", {{"text", "x"}, {"seed", 1.5}}).find("expected \"integer\""),
            std::string::npos);
}

TEST_F(Mcp, TaskTextOverTheLimitIsAnError) {
  Init();
  std::string at(limits::kMaxMcpTaskBytes, '\n');
  EXPECT_EQ(Call("check_task", {{"text", at}}).value("isError", true), false);
  std::string over(limits::kMaxMcpTaskBytes + 1, '\n');
  EXPECT_NE(Err("check_task", {{"text", over}}).find("the limit is 1048576"), std::string::npos);
  EXPECT_NE(Err("simulate_task", {{"text", over}}).find("the limit is"), std::string::npos);
}

TEST_F(Mcp, ExplainDiagnosticGivesMeaningAndFix) {
  Init();
  json r = Ok("explain_diagnostic", {{"id", "CheckWaitNeverBound"}});
  EXPECT_EQ(r["phase"], "static checker");
  EXPECT_EQ(r["severity"], "error");
  EXPECT_NE(r["meaning"].get<std::string>().find("wait for ever"), std::string::npos);
  EXPECT_NE(r["how_to_fix"].get<std::string>().find("Bind"), std::string::npos);
  EXPECT_EQ(r["message_template"], std::string(Info(DiagId::CheckWaitNeverBound).tmpl));
  EXPECT_NE(Err("explain_diagnostic", {{"id", "CheckSpeedAboveMx"}}).find("CheckSpeedAboveMax"),
            std::string::npos);
}

// Every error an agent's task can meet has a written explanation.
TEST(DiagnosticHelp, EveryTaskErrorIsExplained) {
  for (size_t i = 0; i < static_cast<size_t>(DiagId::kCount); ++i) {
    const DiagId id = static_cast<DiagId>(i);
    const std::string_view phase = PhaseOf(id);
    if (phase != "lexer" && phase != "parser" && phase != "static checker" && phase != "run time")
      continue;
    auto h = HelpFor(id);
    ASSERT_TRUE(h) << Info(id).name << " has no row in grammar/diagnostic_help.def";
    EXPECT_GT(h->meaning.size(), 20u) << Info(id).name;
    EXPECT_GT(h->fix.size(), 10u) << Info(id).name;
  }
}

TEST_F(Mcp, SimulateTheSeedsTest5Task) {
  Init();
  json r = Call("simulate_task", {{"text", Slurp("examples/short_task.ilmr")}, {"seed", 1}});
  ASSERT_EQ(r.value("isError", true), false) << r.dump();
  const json& sc = r["structuredContent"];
  EXPECT_EQ(sc["outcome"], "completed");
  EXPECT_EQ(sc["robot"], "moro");
  EXPECT_EQ(sc["world"], "open");
  const json& rep = sc["report"];
  EXPECT_EQ(rep["collisions"], 0);
  EXPECT_EQ(rep["commands_failed"], 0);
  // Four 1.2 m sides and four quarter turns of radius 2 m (c=0.5): back at the start.
  EXPECT_GT(rep["distance_m"].get<double>(), 15.0);
  EXPECT_LT(std::hypot(rep["final_pose"]["x"].get<double>(), rep["final_pose"]["y"].get<double>()),
            0.2);
  // The plot, as an image.
  bool image = false;
  for (const json& c : r["content"])
    if (c["type"] == "image") {
      image = true;
      EXPECT_EQ(c["mimeType"], "image/svg+xml");
      EXPECT_EQ(c["data"].get<std::string>().substr(0, 4), Base64("<svg").substr(0, 4));
    }
  EXPECT_TRUE(image);
  // The same seed, the same figures.
  json again = Ok("simulate_task", {{"text", Slurp("examples/short_task.ilmr")}, {"seed", 1}});
  EXPECT_EQ(again["report"], rep);
}

TEST_F(Mcp, SimulateSaysWhyARunDidNotComplete) {
  Init();
  json rejected = Ok("simulate_task", {{"text", "speed(5)\n"}});
  EXPECT_EQ(rejected["outcome"], "rejected");
  ASSERT_FALSE(rejected["log"].empty());
  EXPECT_NE(rejected["log"][0].get<std::string>().find("task.ilmr:1:7"), std::string::npos);
  json limited = Ok("simulate_task", {{"text", "goahead(100)\n"}, {"max_time", 2}});
  EXPECT_EQ(limited["outcome"], "time_limit");
  EXPECT_FALSE(limited["why"].get<std::string>().empty());
  json hit = Ok("simulate_task", {{"text", "speed(0.5)\ngoahead(45)\n"}, {"world", "corridor"}});
  EXPECT_NE(hit["outcome"], "completed");
  EXPECT_FALSE(hit["why"].get<std::string>().empty());
}

TEST_F(Mcp, SimulatedTimeIsLimited) {
  Init();
  EXPECT_NE(Err("simulate_task", {{"text", "wait(1)\n"}, {"max_time", limits::kMaxMcpSimTime + 1}})
                .find("above the maximum 3600"),
            std::string::npos);
}

// ---- resources -----------------------------------------------------------------

TEST_F(Mcp, ResourcesCoverTheLanguageRobotsWorldsAndSkills) {
  Init();
  json list = Request("resources/list")["result"]["resources"];
  std::set<std::string> uris;
  for (const json& r : list) uris.insert(r["uri"]);
  EXPECT_TRUE(uris.count("ilmr://language"));
  EXPECT_TRUE(uris.count("ilmr://catalog"));
  EXPECT_TRUE(uris.count("ilmr://skills"));
  EXPECT_TRUE(uris.count("ilmr://skills/takebox"));
  for (auto r : BundledRobotNames()) EXPECT_TRUE(uris.count("ilmr://robots/" + std::string(r)));
  for (auto w : sim::BundledWorldNames()) {
    EXPECT_TRUE(uris.count("ilmr://worlds/" + std::string(w)));
    EXPECT_TRUE(uris.count("ilmr://worlds/" + std::string(w) + "/plot"));
  }
  // Every one reads.
  for (const std::string& u : uris) {
    json r = Request("resources/read", {{"uri", u}});
    ASSERT_TRUE(r.contains("result")) << u;
    const json& c = r["result"]["contents"][0];
    EXPECT_TRUE(c.contains("text") || c.contains("blob")) << u;
  }
}

TEST_F(Mcp, TheCatalogResourceIsGeneratedFromTheCatalog) {
  Init();
  json r = Request("resources/read", {{"uri", "ilmr://catalog"}});
  EXPECT_EQ(r["result"]["contents"][0]["text"], ilmr::CommandReference());
  json lang = Request("resources/read", {{"uri", "ilmr://language"}});
  EXPECT_EQ(lang["result"]["contents"][0]["text"], Slurp("docs/LANGUAGE.md"));
}

TEST_F(Mcp, ARobotResourceCarriesItsRanges) {
  Init();
  json r = Request("resources/read", {{"uri", "ilmr://robots/moro"}});
  json moro = json::parse(r["result"]["contents"][0]["text"].get<std::string>());
  EXPECT_EQ(moro["ranges"]["speed_mps"][1], DefaultRobotModel().max_speed);
  EXPECT_EQ(moro["ranges"]["curvature_per_m"][1], DefaultRobotModel().max_curvature);
  EXPECT_FALSE(moro["devices"].empty());
  EXPECT_EQ(moro["robo_ini"], std::string(*BundledRobotText("moro")));
}

TEST_F(Mcp, AWorldResourceAndItsPlot) {
  Init();
  json w = json::parse(
      Request("resources/read", {{"uri", "ilmr://worlds/office"}})["result"]["contents"][0]["text"]
          .get<std::string>());
  EXPECT_EQ(w["name"], "office");
  EXPECT_GT(w["walls"].get<int>(), 0);
  EXPECT_FALSE(w["doors"].empty());
  json plot =
      Request("resources/read", {{"uri", "ilmr://worlds/office/plot"}})["result"]["contents"][0];
  EXPECT_EQ(plot["mimeType"], "image/svg+xml");
  EXPECT_EQ(plot["blob"], Base64(WorldPlot("office")));
  EXPECT_NE(WorldPlot("office").find("<svg"), std::string::npos);
  json none = Request("resources/read", {{"uri", "ilmr://worlds/mars"}});
  EXPECT_EQ(none["error"]["code"], rpc::kResourceNotFound);
}

// ---- the prompt ----------------------------------------------------------------

TEST_F(Mcp, TheWriteTaskPromptCarriesCatalogRulesRobotAndWorld) {
  Init();
  json list = Request("prompts/list")["result"]["prompts"];
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0]["name"], "write_task");
  json r = Request(
      "prompts/get",
      {{"name", "write_task"},
       {"arguments",
        {{"order", "drive to the door on the left"}, {"robot", "moro"}, {"world", "office"}}}});
  const std::string text = r["result"]["messages"][0]["content"]["text"];
  EXPECT_NE(text.find("drive to the door on the left"), std::string::npos);
  EXPECT_NE(text.find("## The movement lock"), std::string::npos);
  EXPECT_NE(text.find("## Blocks and cursors"), std::string::npos);
  EXPECT_NE(text.find(ilmr::CommandReference()), std::string::npos);
  EXPECT_NE(text.find("\"speed_mps\""), std::string::npos);
  EXPECT_NE(text.find("\"name\": \"office\""), std::string::npos);
  EXPECT_EQ(Request("prompts/get", {{"name", "write_task"}})["error"]["code"], rpc::kInvalidParams);
  EXPECT_EQ(
      Request("prompts/get", {{"name", "write_task"},
                              {"arguments", {{"order", "x"}, {"world", "mars"}}}})["error"]["code"],
      rpc::kInvalidParams);
  EXPECT_EQ(Request("prompts/get", {{"name", "nope"}})["error"]["code"], rpc::kInvalidParams);
}

TEST(Base64, Rfc4648Vectors) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64(std::string("\xff\x00", 2)), "/wA=");
}

}  // namespace
}  // namespace ilmr::mcp
