// Option-value checks shared by the command-line tools (CLI11 validators),
// and the help text's lists of bundled names (read from the bundled tables,
// so `--help` names what is really there).
// CLI11's own PositiveNumber lets `nan` through (nan <= 0 is false) and its
// unsigned conversion saturates `18446744073709551616` to 2^64 - 1; these
// refuse both as usage errors (exit 2) with the value in the message.
#pragma once

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <new>
#include <string>
#include <string_view>
#include <vector>

#include "grammar/diagnostics.h"

namespace ilmr::tools {

// What a tool's main says when an allocation failed past everything that
// handles it (BAD-INPUTS T-11): `TOOL: error: out of memory; stopped
// [CliOutOfMemory]` on `out`, exit status 2. It allocates nothing, so it
// works with the memory exhausted.
inline int ReportOutOfMemory(std::string_view tool, std::FILE* out = stderr) {
  const DiagInfo& d = Info(DiagId::CliOutOfMemory);
  auto put = [out](std::string_view s) { std::fwrite(s.data(), 1, s.size(), out); };
  put(tool);
  put(": error: ");
  put(d.tmpl);
  put(" [");
  put(d.name);
  put("]\n");
  std::fflush(out);
  return 2;
}

// A tool's main run so that an allocation that fails anywhere gives a clear
// error and exit status 2, never an abort (std::terminate) with a core dump.
inline int RunGuarded(std::string_view tool, int (*main)(int, char**), int argc, char** argv) {
  try {
    return main(argc, argv);
  } catch (const std::bad_alloc&) {
    return ReportOutOfMemory(tool);
  }
}

// "a, b, c": the bundled robots or worlds for a `--help` line.
inline std::string NameList(const std::vector<std::string_view>& names) {
  std::string out;
  for (std::string_view n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

// A finite number in [lo, hi] (lo excluded when `open_lo`): `nan`, `inf`
// and values beyond the range are refused.
inline CLI::Validator FiniteNumber(double lo, double hi, bool open_lo = false) {
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        double v = 0;
        const char* b = s.data();
        const char* e = s.data() + s.size();
        if (b != e && *b == '+') ++b;
        auto [ptr, ec] = std::from_chars(b, e, v);
        if (ec != std::errc() || ptr != e || b == e) return "`" + s + "` is not a number";
        if (!std::isfinite(v)) return "`" + s + "` is not a finite number";
        if (v < lo || v > hi || (open_lo && v == lo)) {
          return "`" + s + "` is outside " + (open_lo ? "(" : "[") + CLI::detail::to_string(lo) +
                 ", " + CLI::detail::to_string(hi) + "]";
        }
        return {};
      },
      "FINITE", "FiniteNumber");
}

// A whole number 0…2^64-1 written in decimal digits: no sign, no
// saturation, no wrap-around of `-1`.
inline CLI::Validator Unsigned64() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        uint64_t v = 0;
        auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (s.empty() || ec == std::errc::invalid_argument || ptr != s.data() + s.size())
          return "`" + s + "` is not a whole number 0…18446744073709551615";
        if (ec == std::errc::result_out_of_range)
          return "`" + s + "` is larger than 18446744073709551615 (2^64 - 1)";
        return {};
      },
      "UINT64", "Unsigned64");
}

}  // namespace ilmr::tools
