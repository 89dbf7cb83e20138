// The robot model (seed Figure 31/39, ROBO.INI): what the robot has and what
// it may do. The static checker reads its ranges, the runtime its control
// parameters, the simulator its geometry and vehicle kind. Loading never
// fails: a missing or corrupt file, or a bad line, falls back to the built-in
// defaults with a warning naming file, line and what was assumed.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "grammar/diagnostics.h"
#include "grammar/enum_names.h"
#include "grammar/source.h"

namespace ilmr {

// clang-format off
#define ILMR_VEHICLE_KINDS(X) \
  X(FrontSteered, "front_steered") X(Articulated, "articulated") X(DiffDrive, "diffdrive")
// clang-format on
enum class VehicleKind : uint8_t { ILMR_VEHICLE_KINDS(ILMR_ENUMERATOR) };
inline constexpr std::string_view kVehicleKindNames[] = {ILMR_VEHICLE_KINDS(ILMR_ENUM_NAME)};

// What a [SENSORSANDACTUATORS] row is, from its optional sixth column. The
// seed's rows have no such column: they are Any (usable as either).
// clang-format off
#define ILMR_DEVICE_KINDS(X) \
  X(Any, "any") X(Sensor, "sensor") X(Actuator, "actuator") X(Service, "service")
// clang-format on
enum class DeviceKind : uint8_t { ILMR_DEVICE_KINDS(ILMR_ENUMERATOR) };
inline constexpr std::string_view kDeviceKindNames[] = {ILMR_DEVICE_KINDS(ILMR_ENUM_NAME)};
std::string_view DeviceKindName(DeviceKind k);

// [SENSORSANDACTUATORS] row: name id min max [count] [kind].
struct DeviceSpec {
  std::string name;  // lowercase
  int id = 0;
  double min = 0;
  double max = 0;
  int count = 1;
  DeviceKind kind = DeviceKind::Any;

  bool IsSensor() const { return kind == DeviceKind::Any || kind == DeviceKind::Sensor; }
  bool IsActuator() const { return kind == DeviceKind::Any || kind == DeviceKind::Actuator; }
};

// [OBJECTS] row: a recognisable object and its parameters (e.g. colour, size).
struct ObjectSpec {
  std::string name;
  std::vector<std::string> params;
};

// The robot a tool uses when neither its options nor the task's `// robot:`
// comment name one.
inline constexpr std::string_view kDefaultRobot = "moro";

struct RobotModel {
  std::string name = std::string(kDefaultRobot);
  std::string source;  // file it came from, or "built-in"
  // No valid file was read (missing, unreadable or rejected whole): these
  // are ConservativeRobotModel()'s values, speed capped at
  // limits::kDegradedMaxSpeed (BAD-INPUTS M-01, M-03).
  bool degraded = false;
  VehicleKind vehicle = VehicleKind::FrontSteered;

  std::vector<DeviceSpec> devices;
  std::vector<ObjectSpec> objects;
  std::map<std::string, double> colors;
  std::map<std::string, double> identifiers;
  // Every [PARAMETERS] entry, known or not, by lowercase name.
  std::map<std::string, double> parameters;

  // Known parameters, typed (mirrors of `parameters`, filled by the loader).
  double max_time_to_search = 10;                    // s
  double default_speed = 0.3;                        // m/s
  double max_speed = 0.8;                            // m/s
  double pos_interval = 0.5;                         // m, spacing of recorded path points
  double max_curvature = 1.333;                      // 1/m (moro: turning diameter 1.5 m)
  double curinc = 1.0;                               // 1/m/s, maximum curvature rate
  double robot_length = 1.2;                         // m
  double robot_width = 0.6;                          // m
  double followwall_d = 1.0;                         // m
  double bs_security = 1.0;                          // m, security distance of the scanner
  double link_distance = 0.5;                        // m left when the next movement may link
  double pose_tolerance = 0.5;                       // m, `==` between two poses
  double approach_d = 0.5;                           // m, default distance of approach()
  double max_accel = 0.5;                            // m/s^2
  double steering_lag = 0.1;                         // s, first-order lag of the steering
  double scanner_range = 30.0;                       // m
  double scanner_noise = 0.01;                       // m, standard deviation
  double low_battery = 24.0;                         // V
  double body_roll_min = -30, body_roll_max = 30;    // deg
  double body_pitch_min = -30, body_pitch_max = 30;  // deg
  double clearance_min = 0, clearance_max = 1;       // m
  double stall_timeout = 30;                         // s, a movement held longer fails
  double sensor_timeout = 0.5;                       // s, staleness that stops a real robot
  // The protective field (hal/protective_field.h): on unless the file says 0.
  double field = 1;
  double field_margin = 0.05;    // m, left before an obstacle at a stop
  double field_side = 0.03;      // m, widening of the footprint on each side
  double field_reaction = 0.25;  // s, a scan period and a tick
  double field_hold = 1.0;       // s, the way clear before motion resumes

  const DeviceSpec* FindDevice(std::string_view name) const;
  const DeviceSpec* FindDeviceById(int id) const;
  const ObjectSpec* FindObject(std::string_view name) const;
  std::optional<double> FindIdentifier(std::string_view name) const;
  // A [PARAMETERS] entry by name; a known parameter not in the file gives
  // its default (so `lowbattery` always resolves).
  std::optional<double> FindParameter(std::string_view name) const;
  // A stable 64-bit hash of everything above; program images carry it.
  uint64_t Fingerprint() const;
};

std::string_view VehicleKindName(VehicleKind k);

// A known [PARAMETERS] entry: the RobotModel field it sets, its unit, the
// closed range it must lie in, and one line of meaning. One table; the loader,
// docs/ROBOT_MODEL.md (checked by a test) and tools read it.
struct ParameterSpec {
  std::string_view name;   // the field name, as written in [PARAMETERS]
  std::string_view alias;  // another accepted spelling (seed's `lowbattery`), or empty
  double RobotModel::*field;
  std::string_view unit;
  double min;
  double max;
  std::string_view help;
};
std::span<const ParameterSpec> KnownParameters();
// The spec whose name or alias is `name` (case-insensitive), or nullptr.
const ParameterSpec* FindKnownParameter(std::string_view name);

// Vehicle geometry the simulator reads from [PARAMETERS] when a file gives
// it, and otherwise derives from robot_length, robot_width and max_accel
// (docs/SIMULATOR.md). No RobotModel field: a valid value stays in
// `parameters`; one out of range or not a number is dropped with a warning,
// so the derived value applies. Not "unknown": the loader does not warn.
struct OptionalParameterSpec {
  std::string_view name;
  std::string_view unit;
  double min;
  double max;
  std::string_view derived;  // what applies when the file does not give it
  std::string_view help;
};
std::span<const OptionalParameterSpec> OptionalParameters();
// The spec named `name` (case-insensitive), or nullptr.
const OptionalParameterSpec* FindOptionalParameter(std::string_view name);

// The canonical ROBO.INI text of a model: sections in a fixed order, rows
// sorted by name, every known parameter. Parsing it gives the same model;
// Fingerprint() hashes it.
std::string FormatRobotModel(const RobotModel& model);

// The names of the bundled robots (model/models/*.ini).
std::vector<std::string_view> BundledRobotNames();
// The ROBO.INI text of a bundled robot, or nullopt.
std::optional<std::string_view> BundledRobotText(std::string_view name);

// The bundled moro model, parsed once (the robot when none is named).
const RobotModel& DefaultRobotModel();
// What a missing, unreadable or rejected ROBO.INI falls back to: moro's
// geometry and sensors with the most conservative envelope — speed at most
// limits::kDegradedMaxSpeed, default speed 0.1 m/s, max_curvature 1 1/m —
// named `defaults`, source "built-in (degraded)", `degraded` set. Never
// "typical" values: a typo in a file can only make the robot slower.
const RobotModel& ConservativeRobotModel();

// Parses ROBO.INI text. Problems in values become warnings in `diags` (file
// `file`) and the value keeps its default. A syntax error (a line that is no
// row of its section, a malformed `[TAG`) or more than kMaxModelWarnings
// problems reject the file whole (ModelFileRejected, no partial merge): the
// result is ConservativeRobotModel().
RobotModel ParseRobotModel(const SourceManager& sm, FileId file, DiagnosticEngine& diags);
// `--robot NAME|FILE`: a bundled name, else a file path. A missing file gives
// ModelFileMissing and ConservativeRobotModel(); an unknown bare name (no `/`
// or `.`) gives ModelUnknownRobot and nullopt.
std::optional<RobotModel> LoadRobotModel(std::string_view name_or_file, SourceManager& sm,
                                         DiagnosticEngine& diags);

}  // namespace ilmr
