// Fuzz target `image`: bytes as a program image → load → verify → run a
// bounded number of ticks on the simulator. The input is resealed (its CRC
// trailer rewritten) first, so the fuzzer explores the parser and verifier
// behind the checksum (the checksum itself is covered by unit tests).
// Properties: ReadImage never crashes; whatever it accepts passes Verify and
// runs 100 ticks without a crash, and no drive command beyond the model's
// limits or non-finite reaches the HAL (fuzz_stack.h).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "bytecode/image.h"
#include "bytecode/verify.h"
#include "fuzz_stack.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ilmr;
  std::vector<uint8_t> bytes(data, data + size);
  SealImage(bytes);
  auto p = ReadImage(bytes);
  if (!p) return 0;
  if (auto v = Verify(*p); !v) fuzz::Violation("ReadImage accepted what Verify refuses");
  fuzz::RunBounded(*p, fuzz::Model(size), fuzz::World(size / 3), 100);
  return 0;
}
