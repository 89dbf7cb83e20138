// The JSON-RPC messages (tools/rpc/rpc.h): the code table, the builders and
// Decode/Validate, one rule at a time, for each dialect.
#include "tools/rpc/rpc.h"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

namespace ilmr::rpc {
namespace {

using Kind = Message::Kind;

TEST(Codes, TheTableKeepsJsonRpcsOwnCodesAndServerCodesInTheirRanges) {
  std::set<std::string_view> names;
  for (const CodeInfo& c : kCodes) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    EXPECT_FALSE(c.meaning.empty()) << c.name;
    EXPECT_FALSE(c.who.empty()) << c.name;
    // JSON-RPC reserves -32768..-32000; servers use -32000..-32099, the LSP
    // -32899..-32800; the rest are JSON-RPC 2.0's five.
    const bool server = c.code <= -32000 && c.code >= -32099;
    const bool lsp = c.code <= -32800 && c.code >= -32899;
    const bool standard = c.code == -32700 || (c.code <= -32600 && c.code >= -32603);
    EXPECT_TRUE(server || lsp || standard) << c.name << " " << c.code;
  }
  EXPECT_EQ(kParseError, -32700);
  EXPECT_EQ(kInvalidRequest, -32600);
  EXPECT_EQ(kMethodNotFound, -32601);
  EXPECT_EQ(kInvalidParams, -32602);
  EXPECT_EQ(kInternalError, -32603);
}

// docs/LIVE.md's error table lists exactly the codes codes.def gives the
// link (its own and JSON-RPC's), so neither drifts from the other.
TEST(Codes, TheLinksDocsListItsCodes) {
  std::ifstream in(ILMR_SOURCE_DIR "/docs/LIVE.md");
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const size_t at = doc.find("### Errors");
  ASSERT_NE(at, std::string::npos);
  const std::string table = doc.substr(at, doc.find("\n### ", at + 1) - at);
  std::set<int> documented, table_codes;
  const std::regex row(R"(\n\| (-32\d\d\d) \|)");
  for (auto it = std::sregex_iterator(table.begin(), table.end(), row);
       it != std::sregex_iterator(); ++it)
    documented.insert(std::stoi((*it)[1]));
  for (const CodeInfo& c : kCodes)
    if (c.who == "all" || c.who.find("link") != std::string_view::npos) table_codes.insert(c.code);
  EXPECT_EQ(documented, table_codes);
}

TEST(Builders, EachMessageHasItsMembers) {
  EXPECT_EQ(Reply(7, {{"a", 1}}), json::parse(R"({"jsonrpc":"2.0","id":7,"result":{"a":1}})"));
  EXPECT_EQ(Error("x", kInvalidParams, "missing `line`"),
            json::parse(R"({"jsonrpc":"2.0","id":"x","error":{"code":-32602,
                            "message":"missing `line`"}})"));
  EXPECT_EQ(Error(nullptr, kTooLarge, "big", {{"n", 3}})["error"]["data"]["n"], 3);
  EXPECT_FALSE(Error(nullptr, kTooLarge, "big")["error"].contains("data"));
  EXPECT_EQ(Notify("pose", {{"t", 1}}),
            json::parse(R"({"jsonrpc":"2.0","method":"pose","params":{"t":1}})"));
  EXPECT_EQ(Call(3, "status", json::object()),
            json::parse(R"({"jsonrpc":"2.0","id":3,"method":"status","params":{}})"));
  EXPECT_EQ(MethodNotFound(1, "nope")["error"]["message"], "no method `nope`");
}

TEST(Builders, DumpIsOneCompactLineAndSurvivesBadUtf8) {
  EXPECT_EQ(Dump(Notify("e", {{"s", "a\nb"}})),
            R"({"jsonrpc":"2.0","method":"e","params":{"s":"a\nb"}})");
  EXPECT_NO_THROW(Dump(Notify("e", {{"s", std::string("\xff\xfe")}})));
}

TEST(Validate, ARequestANotificationAndAResponse) {
  Message r = Decode(R"({"jsonrpc":"2.0","id":1,"method":"status","params":{"a":2}})");
  ASSERT_EQ(r.kind, Kind::kRequest);
  EXPECT_EQ(r.id, 1);
  EXPECT_EQ(r.method, "status");
  EXPECT_EQ(r.params["a"], 2);
  Message n = Decode(R"({"jsonrpc":"2.0","method":"exit"})");
  EXPECT_EQ(n.kind, Kind::kNotification);
  EXPECT_EQ(n.params, json::object());  // absent params read as {}
  EXPECT_EQ(Decode(R"({"jsonrpc":"2.0","method":"x","params":null})").params, json::object());
  Message resp = Decode(R"({"jsonrpc":"2.0","id":"ilmr-1","result":null})");
  EXPECT_EQ(resp.kind, Kind::kResponse);
  EXPECT_EQ(resp.id, "ilmr-1");
  EXPECT_EQ(Decode(R"({"jsonrpc":"2.0","id":2,"error":{"code":1}})").kind, Kind::kResponse);
}

// The error reply a bad message gets: its code, id and message.
struct Bad {
  const char* text;
  int code;
  json id;
  const char* message;
};

TEST(Validate, EachFaultHasItsCodeIdAndMessage) {
  const Bad cases[] = {
      {"{", kParseError, nullptr, "malformed JSON"},
      {"[1,2]", kInvalidRequest, nullptr, "batches are not supported; send one object a message"},
      {"42", kInvalidRequest, nullptr, "a message is one JSON-RPC 2.0 object"},
      {R"({"jsonrpc":"2.0","id":{"a":1},"method":"m"})", kInvalidRequest, nullptr,
       "`id` must be a string or an integer"},
      {R"({"jsonrpc":"2.0","id":1.5,"method":"m"})", kInvalidRequest, nullptr,
       "`id` must be a string or an integer"},
      {R"({"jsonrpc":"1.0","id":1,"method":"m"})", kInvalidRequest, 1, "`jsonrpc` must be \"2.0\""},
      {R"({"jsonrpc":3,"id":1,"method":"m"})", kInvalidRequest, 1, "`jsonrpc` must be \"2.0\""},
      {R"({"id":1,"method":"m"})", kInvalidRequest, 1, "`jsonrpc` must be \"2.0\""},
      {R"({"jsonrpc":"2.0","id":1})", kInvalidRequest, 1, "no `method`"},
      {R"({"jsonrpc":"2.0","id":1,"method":7})", kInvalidRequest, 1, "`method` must be a string"},
      {R"({"jsonrpc":"2.0","id":1,"method":"m","params":[1]})", kInvalidParams, 1,
       "`params` must be an object"},
      {R"({"jsonrpc":"2.0","id":1,"method":"m","params":3})", kInvalidParams, 1,
       "`params` must be an object"},
  };
  for (const Bad& b : cases) {
    Message m = Decode(b.text);
    ASSERT_EQ(m.kind, Kind::kInvalid) << b.text;
    EXPECT_EQ(m.body["jsonrpc"], "2.0") << b.text;
    EXPECT_EQ(m.body["id"], b.id) << b.text;
    EXPECT_EQ(m.body["error"]["code"], b.code) << b.text;
    EXPECT_EQ(m.body["error"]["message"], b.message) << b.text;
  }
}

TEST(Validate, ANotificationIsNeverAnsweredForItsParams) {
  Message m = Decode(R"({"jsonrpc":"2.0","method":"m","params":3})");
  EXPECT_EQ(m.kind, Kind::kInvalid);
  EXPECT_TRUE(m.body.is_null());
}

TEST(Validate, TheDialectsDifferOnlyWhereTheirProtocolsDo) {
  const Dialect mcp{.null_id = false, .array_params = false, .framing_hint = {}};
  const Dialect lsp{.null_id = true, .array_params = true, .framing_hint = {}};
  const Dialect link{
      .null_id = true, .array_params = false, .framing_hint = "one message per line"};
  const char* null_id = R"({"jsonrpc":"2.0","id":null,"method":"m"})";
  EXPECT_EQ(Decode(null_id, lsp).kind, Kind::kRequest);
  EXPECT_EQ(Decode(null_id, link).kind, Kind::kRequest);
  EXPECT_EQ(Decode(null_id, mcp).body["error"]["code"], kInvalidRequest);
  const char* array = R"({"jsonrpc":"2.0","id":1,"method":"m","params":[1]})";
  EXPECT_EQ(Decode(array, lsp).params, json::array({1}));
  EXPECT_EQ(Decode(array, mcp).body["error"]["code"], kInvalidParams);
  EXPECT_EQ(Decode("[1]", lsp).body["error"]["code"], kInvalidRequest);  // a batch, not params
  EXPECT_EQ(
      Decode(R"({"jsonrpc":"2.0","id":1,"method":"m","params":3})", lsp).body["error"]["message"],
      "`params` must be an object or an array");
  EXPECT_EQ(Decode("{", link).body["error"]["message"], "malformed JSON; one message per line");
}

TEST(Validate, NoMessageThrows) {
  for (const char* text : {"", "null", "\"x\"", "true", "\xff\xfe\x00garbage", "{}",
                           R"({"jsonrpc":"2.0","method":"m","params":{"a":[]}})",
                           R"({"jsonrpc":["2.0"],"method":{}})"}) {
    EXPECT_NO_THROW(Decode(text)) << text;
  }
}

}  // namespace
}  // namespace ilmr::rpc
