// Mutated programs never crash the VM: the code words of a lowered figure are
// changed at random (a fixed seed, so failures reproduce) and the result is
// run for a bounded number of ticks without the verifier in front, so the
// dispatch loop's own checks are what stands between a bad word and memory.
// Run under ILMR_SANITIZE=ON for the full value of this test.
#include <gtest/gtest.h>

#include <random>

#include "bytecode/compile.h"
#include "tests/vm/harness.h"

namespace ilmr::test {
namespace {

Program Figure20() {
  SourceManager sm;
  DiagnosticEngine diags;
  CompileOptions opt;
  opt.skill_dirs = {std::string(ILMR_SOURCE_DIR) + "/stdlib_skills"};
  auto r = CompileFile(
      std::string(ILMR_SOURCE_DIR) + "/grammar/examples/valid/fig20_bring_two_boxes.ilmr", opt, sm,
      diags);
  EXPECT_TRUE(r.ok());
  return r.ok() ? std::move(r.value()) : Program{};
}

TEST(Fuzz, MutatedCodeRunsOrFailsCleanly) {
  const Program base = Figure20();
  ASSERT_FALSE(base.code.empty());
  std::mt19937 rng(20031);
  int errors = 0;
  for (int round = 0; round < 150; ++round) {
    Program p = base;
    int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      size_t at = rng() % p.code.size();
      switch (rng() % 3) {
        case 0:
          p.code[at] = rng() % (static_cast<uint32_t>(OpCode::kCount) + 2);
          break;
        case 1:
          p.code[at] = rng() % 64;
          break;
        default:
          p.code[at] = static_cast<uint32_t>(rng());
          break;
      }
    }
    Harness h(std::move(p));
    h.script.by_name["sensor"].report_after = 3;
    h.script.by_name["findtarget"].report_after = 2;
    h.Run(300);
    errors += h.Count(EventKind::RuntimeError) > 0 ? 1 : 0;
  }
  // Most mutations hit something the dispatch loop refuses.
  EXPECT_GT(errors, 15);
}

}  // namespace
}  // namespace ilmr::test
