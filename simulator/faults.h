// The faults the simulator can inject (`ilmr-run --fault KIND@T[:VALUE][,until=U]`,
// repeatable, and Simulator::InjectFault in tests): one table of kinds, each
// with the sensor or part it hits, its value and one line of meaning. The
// table drives the parser, `ilmr-run --help` (FaultKindsHelp) and the kinds
// table of docs/RELIABILITY.md (FaultReference, `ilmr-docs`); the fault
// table there lists the same kinds with the measured response of each (a
// test checks that every kind is there).
//
//   KIND@T            from T (virtual seconds) to the end of the run
//   KIND@T:V          with the kind's value V (only kinds that take one)
//   KIND@T,until=U    ... and only until U (any kind)
//   KIND@T:V,until=U  both; `KIND@T:until=U` is accepted too (the default V)
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "grammar/result.h"
#include "simulator/simulator.h"

namespace ilmr::sim {

struct FaultSpec {
  std::string_view name;  // as written in --fault
  hal::SensorId sensor;   // what it hits (Device for the robot's own parts)
  FaultKind kind;
  std::string_view arg;   // the argument's meaning with its unit, or empty
  double default_value;   // the argument when none is given
  std::string_view help;  // one line
};

// The syntax as --help and the docs spell it.
inline constexpr std::string_view kFaultSyntax = "KIND@T[:VALUE][,until=U]";

std::span<const FaultSpec> FaultSpecs();
// "KIND@T[:VALUE][,until=U]" as a Fault; the error names what is wrong.
Result<Fault> ParseFault(std::string_view spec);
// The fault as --fault spells it (canonical: the replay log writes it).
std::string FormatFault(const Fault& f);
// The kind names, comma-separated (for errors).
std::string FaultNames();
// The kinds for --help: each name, with `:VALUE (meaning, default)` where it
// takes one.
std::string FaultKindsHelp();
// The kinds table of docs/RELIABILITY.md (`ilmr-docs`'s section "faults").
std::string FaultReference();

}  // namespace ilmr::sim
