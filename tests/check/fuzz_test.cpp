// Robustness: random token soup and mutated valid examples go through Parse
// and Check without a crash or a hang (bounded, fixed seed, well under 3 s).
#include <chrono>
#include <random>

#include "check_helpers.h"

namespace ilmr {
namespace {

const char* const kTokens[] = {
    "goahead", "turn",       "(",        ")",          ",",        "=",          "d=",
    "c=",      "speed",      "wait",     "break",      "record",   "close",      "if",
    "endif",   "while",      "endwhile", "check",      "checkend", "priority",   "highest",
    "door",    "scanner",    "sensor",   "x",          "y",        ".",          "x",
    "1",       "-2.5",       "0",        "/",          "*",        "+",          "-",
    "<",       "==",         ">=",       "=>",         "\n",       "\n",         "\n",
    "\n\n",    ":",          "Takebox",  "go_charger", "A1",       "A1:",        "createpath",
    "init",    "actuator",   "brake",    "on",         "locate",   "lowbattery", "clear",
    " ",       "followwall", "left",     "middle",     "gotoxy",   "r",          "savepos",
    "p1",      "bodypose",   "rc=",      "//c"};

// One source manager, robot model and library table for all rounds: each
// round checks against a copy of the table (as a tool checking many tasks does).
struct Harness {
  SourceManager sm;
  DiagnosticEngine setup;
  RobotModel model;
  SkillTable lib;
  Harness() {
    if (auto m = LoadRobotModel("moro", sm, setup)) model = *m;
    lib.LoadDir((test::SourceDir() / "stdlib_skills").string(), sm, setup);
  }
};

void CheckSurvives(const std::string& text) {
  static Harness h;
  DiagnosticEngine diags;
  FileId f = h.sm.Add("fuzz.ilmr", text);
  Ast ast = Parse(h.sm, f, diags);
  SkillTable skills = h.lib;
  Check(ast, skills, h.model, h.sm, diags);
  // Every diagnostic has a registered id and a message.
  for (const auto& d : diags.All()) {
    ASSERT_LT(static_cast<size_t>(d.id), static_cast<size_t>(DiagId::kCount));
    ASSERT_FALSE(d.message.empty());
  }
}

TEST(CheckFuzz, RandomTokenSoupNeverCrashes) {
  std::mt19937 rng(20031);
  auto start = std::chrono::steady_clock::now();
  for (int round = 0; round < 300; ++round) {
    std::string text;
    int n = std::uniform_int_distribution<int>(1, 60)(rng);
    for (int i = 0; i < n; ++i) {
      text += kTokens[std::uniform_int_distribution<size_t>(0, std::size(kTokens) - 1)(rng)];
    }
    CheckSurvives(text);
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(3));
}

TEST(CheckFuzz, MutatedExamplesNeverCrash) {
  std::mt19937 rng(56);
  auto files = test::IlmrFiles(test::SourceDir() / "grammar/examples/valid");
  ASSERT_FALSE(files.empty());
  auto start = std::chrono::steady_clock::now();
  for (int round = 0; round < 200; ++round) {
    std::string text = test::ReadText(files[static_cast<size_t>(round) % files.size()]);
    int edits = std::uniform_int_distribution<int>(1, 8)(rng);
    for (int e = 0; e < edits && !text.empty(); ++e) {
      size_t at = std::uniform_int_distribution<size_t>(0, text.size() - 1)(rng);
      switch (std::uniform_int_distribution<int>(0, 2)(rng)) {
        case 0:
          text.erase(at, 1);
          break;
        case 1:
          text.insert(
              at, kTokens[std::uniform_int_distribution<size_t>(0, std::size(kTokens) - 1)(rng)]);
          break;
        default:
          text[at] = "()=,\n:0a-"[std::uniform_int_distribution<int>(0, 8)(rng)];
      }
    }
    CheckSurvives(text);
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(3));
}

TEST(CheckFuzz, ManyArgumentsAndOptionalsStayFast) {
  std::string args;
  for (int i = 0; i < 250; ++i) args += (i ? ",1" : "1");
  auto start = std::chrono::steady_clock::now();
  CheckSurvives("createpath(p," + args + ",2)\nsensor(scanner," + args + ")\ngotoxy(" + args +
                ")\n");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
}

}  // namespace
}  // namespace ilmr
