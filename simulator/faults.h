// The faults the simulator can inject (`ilmr-run --fault KIND@T[:ARGS]`,
// repeatable, and Simulator::InjectFault in tests): one table of kinds, each
// with the sensor or part it hits, its argument and one line of meaning.
// docs/RELIABILITY.md's fault table lists the same kinds with the measured
// response of each (a test checks that every kind is there).
//
//   KIND@T            from T (virtual seconds) to the end of the run
//   KIND@T:V          with the kind's argument V (see the table)
//   KIND@T:V,until=U  ... and only until U; `until=U` alone keeps the default V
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

std::span<const FaultSpec> FaultSpecs();
// "KIND@T[:ARGS]" as a Fault; the error names what is wrong.
Result<Fault> ParseFault(std::string_view spec);
// The fault as --fault spells it (canonical: the replay log writes it).
std::string FormatFault(const Fault& f);
// The kind names, comma-separated (for --help and errors).
std::string FaultNames();

}  // namespace ilmr::sim
