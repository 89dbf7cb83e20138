// The fault table and the --fault syntax (see faults.h).
#include "simulator/faults.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <limits>

namespace ilmr::sim {
namespace {

using hal::SensorId;
constexpr double kForever = std::numeric_limits<double>::infinity();

constexpr FaultSpec kFaults[] = {
    {"scanner-frozen", SensorId::Scanner, FaultKind::Freeze, "", 0,
     "the laser scanner stops publishing (its last scan grows stale)"},
    {"scanner-nan", SensorId::Scanner, FaultKind::NonFinite, "", 0, "every scan has a NaN range"},
    {"scanner-stale", SensorId::Scanner, FaultKind::Stale, "age, s", 2,
     "scans arrive with a timestamp this old"},
    {"scanner-stuck", SensorId::Scanner, FaultKind::Repeat, "", 0,
     "the scanner repeats its last scan with fresh timestamps (a stuck driver)"},
    {"scanner-range", SensorId::Scanner, FaultKind::OutOfRange, "", 0,
     "every scan has a beam at -1 m (out of range)"},
    {"odometry-frozen", SensorId::Odometry, FaultKind::Freeze, "", 0, "odometry stops publishing"},
    {"odometry-nan", SensorId::Odometry, FaultKind::NonFinite, "", 0,
     "odometry publishes a NaN pose"},
    {"odometry-stale", SensorId::Odometry, FaultKind::Stale, "age, s", 2,
     "odometry arrives with a timestamp this old"},
    {"odometry-jump", SensorId::Odometry, FaultKind::Jump, "jump, m", 1,
     "the dead-reckoning pose jumps this far along x, once"},
    {"fix-frozen", SensorId::NavFix, FaultKind::Freeze, "", 0,
     "the navigation subsystem stops publishing fixes"},
    {"fix-nan", SensorId::NavFix, FaultKind::NonFinite, "", 0, "navigation fixes are NaN"},
    {"camera-frozen", SensorId::Camera, FaultKind::Freeze, "", 0,
     "the camera stops publishing sightings"},
    {"camera-nan", SensorId::Camera, FaultKind::NonFinite, "", 0,
     "the camera publishes a NaN sighting"},
    {"battery-nan", SensorId::Battery, FaultKind::NonFinite, "", 0, "the battery reading is NaN"},
    {"battery-range", SensorId::Battery, FaultKind::OutOfRange, "", 0,
     "the battery reads three times low_battery (out of range)"},
    {"battery-drop", SensorId::Battery, FaultKind::BatteryDrop, "rate, V/s", 1,
     "the battery voltage falls this fast"},
    {"battery-noise", SensorId::Battery, FaultKind::BatteryNoise, "swing, V", 0.3,
     "the battery reading swings this far above and below the true voltage, alternately"},
    {"drive-stuck", SensorId::Device, FaultKind::DriveStuck, "", 0,
     "the drive stops following its speed command: the wheels stand still"},
    {"steering-stuck", SensorId::Device, FaultKind::SteeringStuck, "", 0,
     "the steering actuator stays at the curvature it had"},
    {"wheel-slip", SensorId::Device, FaultKind::WheelSlip, "odometry / ground", 1.5,
     "the wheels slip: odometry counts this many times the ground's motion"},
    {"request-lost", SensorId::Device, FaultKind::RequestLost, "", 0,
     "requests (actuator, manipulate, movemode, ...) are never acknowledged"},
    {"estop", SensorId::Device, FaultKind::EStop, "", 0,
     "the emergency stop is pressed (released at until=U): the drive brakes, every task halts"},
};

bool ToNumber(std::string_view s, double* out) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(*out);
}

std::string Shortest(double v) {
  return fmt::format("{}", v);
}

}  // namespace

std::span<const FaultSpec> FaultSpecs() {
  return kFaults;
}

std::string FaultNames() {
  std::string out;
  for (const FaultSpec& f : kFaults) out += (out.empty() ? "" : ", ") + std::string(f.name);
  return out;
}

Result<Fault> ParseFault(std::string_view spec) {
  const size_t at = spec.find('@');
  if (at == std::string_view::npos) return Error{"no `@T`"};
  const std::string_view name = spec.substr(0, at);
  const FaultSpec* kind = nullptr;
  for (const FaultSpec& f : kFaults) {
    if (f.name == name) kind = &f;
  }
  if (kind == nullptr) return Error{fmt::format("unknown fault `{}`", name)};
  // T, then `:VALUE` and/or `,until=U`.
  std::string_view rest = spec.substr(at + 1);
  const size_t sep = rest.find_first_of(":,");
  std::string_view args;
  bool value_allowed = false;
  if (sep != std::string_view::npos) {
    value_allowed = rest[sep] == ':';
    args = rest.substr(sep + 1);
    rest = rest.substr(0, sep);
    if (args.empty()) return Error{fmt::format("nothing after `{}`", spec.back())};
  }
  Fault f{kind->sensor, kind->kind, 0, kForever, kind->default_value};
  if (!ToNumber(rest, &f.from) || f.from < 0)
    return Error{fmt::format("the time `{}` is not a number of seconds >= 0", rest)};
  while (!args.empty()) {
    const size_t comma = args.find(',');
    const std::string_view a = args.substr(0, comma);
    args = comma == std::string_view::npos ? std::string_view{} : args.substr(comma + 1);
    if (a.substr(0, 6) == "until=") {
      if (std::isfinite(f.until)) return Error{fmt::format("`until=` twice in `{}`", spec)};
      if (!ToNumber(a.substr(6), &f.until) || f.until <= f.from)
        return Error{fmt::format("`{}` is not a time after {}", a, Shortest(f.from))};
      value_allowed = false;
    } else if (value_allowed && !kind->arg.empty()) {
      if (!ToNumber(a, &f.value))
        return Error{fmt::format("the {} `{}` is not a number", kind->arg, a)};
      if (kind->kind != FaultKind::Jump && f.value <= 0)
        return Error{fmt::format("the {} must be > 0", kind->arg)};
      value_allowed = false;
    } else {
      return Error{kind->arg.empty()
                       ? fmt::format("`{}` takes no value, only `,until=U`", kind->name)
                       : fmt::format("unexpected `{}`; the form is {}", a, kFaultSyntax)};
    }
  }
  return f;
}

std::string FaultKindsHelp() {
  std::string out;
  for (const FaultSpec& f : kFaults) {
    if (!out.empty()) out += ", ";
    out += f.name;
    if (!f.arg.empty())
      out += fmt::format(":VALUE ({}, default {})", f.arg, Shortest(f.default_value));
  }
  return out;
}

std::string FaultReference() {
  std::string out = fmt::format(
      "<!-- Generated by `ilmr-docs --write docs/RELIABILITY.md` from the fault table of "
      "simulator/faults.cpp; edit the table, not this section. -->\n\n"
      "`{}`: T and U in virtual seconds; VALUE only for the kinds that take one.\n\n",
      kFaultSyntax);
  out += "| kind | hits | VALUE (default) | what it does |\n|---|---|---|---|\n";
  for (const FaultSpec& f : kFaults) {
    const std::string value =
        f.arg.empty() ? std::string("—") : fmt::format("{} ({})", f.arg, Shortest(f.default_value));
    out += fmt::format(
        "| `{}` | {} | {} | {} |\n", f.name,
        f.sensor == SensorId::Device ? std::string_view("robot") : hal::SensorName(f.sensor), value,
        f.help);
  }
  return out;
}

std::string FormatFault(const Fault& f) {
  for (const FaultSpec& k : kFaults) {
    if (k.kind != f.kind || (k.sensor != f.sensor && k.sensor != SensorId::Device)) continue;
    std::string out = fmt::format("{}@{}", k.name, Shortest(f.from));
    std::string args;
    if (!k.arg.empty()) args = Shortest(f.value);
    if (!args.empty()) out += ":" + args;
    if (std::isfinite(f.until)) out += fmt::format(",until={}", Shortest(f.until));
    return out;
  }
  return "?";
}

}  // namespace ilmr::sim
