// The robot model (seed Figure 31/39, ROBO.INI): what the robot has and what
// it may do. The static checker reads its ranges, the runtime its control
// parameters, the simulator its geometry and vehicle kind. Loading fails
// closed: a missing or corrupt file falls back to the conservative built-in
// model, a bad value to its key's conservative value (the model is then
// *degraded*: slower and narrower, never wider), and a value no conservative
// value exists for (the geometry) refuses the model. Each problem is a
// diagnostic naming file, line and what was assumed.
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

// Why a model is degraded: one problem of its file, as its diagnostic said
// it (line 0 when the problem is the file as a whole: missing, rejected).
struct ModelReason {
  uint32_t line = 0, col = 0;
  std::string key;  // the key it concerns (`max_speed`), or empty
  std::string message;
  DiagId id{};
};

struct RobotModel {
  std::string name = std::string(kDefaultRobot);
  std::string source;  // file it came from (`<bundled>/NAME.ini` for a bundled one)
  // A value of the file was bad, misspelt or contradictory (each key then
  // has its conservative value, and the speed is capped at
  // limits::kDegradedMaxSpeed), or no valid file was read at all
  // (ConservativeRobotModel()): BAD-INPUTS M-01, M-03, M-04, M-05, M-07.
  bool degraded = false;
  std::vector<ModelReason> reasons;  // why degraded, in file order
  // The file gave a value no conservative value exists for (ModelRefused,
  // ModelDeviceRange): this model must not be used; LoadRobotModel gives
  // nullopt. ParseRobotModel's result then holds the conservative model.
  bool refused = false;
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
  double field_margin = 0.02;       // m, left before an obstacle at a stop
  double field_side = 0;            // m, widening of the footprint on each side
  double field_reaction = 0.1;      // s, the tick and the drive's latency
  double field_hold = 1.0;          // s, the way clear before motion resumes
  double field_moving_speed = 1.0;  // m/s, how fast something seen moving may come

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

// What a bad entry of a [PARAMETERS] key becomes — out of range, not a
// number, misspelt (an unknown key near it counts as this key, missing), or
// contradictory (a min above its max, default_speed above max_speed):
//   Conservative  the key's `conservative` value (the model is degraded); a
//                 range end whose `pair` is good collapses onto it instead
//                 (a range of one point, never wider than the file meant)
//   Derived       dropped: the simulator derives it (the model is degraded)
//   Refuse        no value is safe to assume (geometry): the model is refused
// clang-format off
#define ILMR_ON_BAD(X) X(Conservative, "conservative") X(Derived, "derived") X(Refuse, "refuse")
// clang-format on
enum class OnBad : uint8_t { ILMR_ON_BAD(ILMR_ENUMERATOR) };
inline constexpr std::string_view kOnBadNames[] = {ILMR_ON_BAD(ILMR_ENUM_NAME)};

// A [PARAMETERS] key: the RobotModel field it sets (or none: the simulator's
// optional geometry, kept in `parameters` and derived when absent), its
// unit, the closed range it must lie in, what a bad entry becomes, and one
// line of meaning. The model's one key table (robot_model_tables.cpp); the
// loader, ConservativeRobotModel(), docs/ROBOT_MODEL.md (checked by a test)
// and tools read it.
struct ParameterSpec {
  std::string_view name;      // the field name, as written in [PARAMETERS]
  std::string_view alias;     // another accepted spelling (seed's `lowbattery`), or empty
  double RobotModel::*field;  // nullptr: an optional key, see `derived`
  std::string_view unit;
  double min;
  double max;
  OnBad on_bad;
  double conservative;       // OnBad::Conservative: what a bad entry becomes
  std::string_view pair;     // the other end of a min…max range, or empty
  std::string_view derived;  // field == nullptr: what applies when the file does not give it
  std::string_view help;
};
// Every key of the table, those with a field first.
std::span<const ParameterSpec> ModelKeys();
// The keys with a RobotModel field.
std::span<const ParameterSpec> KnownParameters();
// The simulator's vehicle geometry, read from `parameters` when a file gives
// it and otherwise derived from robot_length, robot_width and max_accel
// (docs/SIMULATOR.md): the keys without a field.
std::span<const ParameterSpec> OptionalParameters();
// The key whose name or alias is `name` (case-insensitive), or nullptr.
const ParameterSpec* FindModelKey(std::string_view name);
// The same among KnownParameters() / OptionalParameters().
const ParameterSpec* FindKnownParameter(std::string_view name);
const ParameterSpec* FindOptionalParameter(std::string_view name);
std::string_view OnBadName(OnBad r);

// "workpartner (model/models/workpartner.ini)": the model and the file it
// came from, for messages that refuse something because of its limits.
std::string ModelWhere(const RobotModel& model);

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
// geometry and sensors with every key of OnBad::Conservative at its
// conservative value (max_speed limits::kDegradedMaxSpeed, default_speed
// 0.1 m/s, max_curvature 0.2 1/m, …), named `defaults`, source "built-in
// (degraded)", `degraded` set. Never "typical" values.
const RobotModel& ConservativeRobotModel();

// Parses ROBO.INI text. Problems become diagnostics in `diags` (file
// `file`), in line order. A bad, misspelt or contradictory value takes its
// key's OnBad rule and degrades the model (`reasons`); one of OnBad::Refuse,
// or a device row with min above max, refuses it (`refused`, an Error). A
// syntax error (a line that is no row of its section, a malformed `[TAG`) or
// more than kMaxModelWarnings problems reject the file whole
// (ModelFileRejected, no partial merge): the result is
// ConservativeRobotModel().
RobotModel ParseRobotModel(const SourceManager& sm, FileId file, DiagnosticEngine& diags);
// `--robot NAME|FILE`: a bundled name, else a file path. A missing file gives
// ModelFileMissing and ConservativeRobotModel(); an unknown bare name (no `/`
// or `.`) gives ModelUnknownRobot and nullopt, a refused file nullopt.
std::optional<RobotModel> LoadRobotModel(std::string_view name_or_file, SourceManager& sm,
                                         DiagnosticEngine& diags);

}  // namespace ilmr
