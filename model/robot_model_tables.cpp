// The robot model's tables and everything around the parser: the known
// parameters (one row each: field, unit, range, meaning), kind names,
// lookups, the canonical ROBO.INI form and its fingerprint, the bundled
// robots compiled in from model/models/*.ini, and LoadRobotModel.
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>

#include "grammar/ascii.h"
#include "grammar/limits.h"
#include "grammar/result.h"
#include "model/robot_model.h"

namespace ilmr {

// Generated from model/models/*.ini by cmake/embed_files.cmake: {stem, text}.
extern const std::span<const std::pair<std::string_view, std::string_view>> kBundledModels;

namespace {

using M = RobotModel;

// Every known [PARAMETERS] entry. Ranges are closed; a lower bound like 0.01
// stands for "positive" (a zero speed limit or curvature would stop the robot).
constexpr ParameterSpec kParameters[] = {
    {"max_time_to_search", "", &M::max_time_to_search, "s", 0, 3600,
     "how long sensor() and findtarget() look before they fail"},
    {"default_speed", "", &M::default_speed, "m/s", 0, 10,
     "speed of movements before any speed() command; at most max_speed"},
    {"max_speed", "", &M::max_speed, "m/s", 0.01, 10,
     "largest speed forwards or backwards; speed(v) must be within ±max_speed"},
    {"pos_interval", "", &M::pos_interval, "m", 0.01, 100, "spacing of the points record() stores"},
    {"max_curvature", "", &M::max_curvature, "1/m", 0.01, 100,
     "tightest turn, 1/(turning radius); turn(c=…) must be within ±max_curvature"},
    {"curinc", "", &M::curinc, "1/(m·s)", 0.01, 100,
     "largest rate of change of curvature (Δc of the position controller)"},
    {"robot_length", "", &M::robot_length, "m", 0.01, 100, "length of the body"},
    {"robot_width", "", &M::robot_width, "m", 0.01, 100,
     "width of the body; obstacle avoidance checks 1.2 × robot_width"},
    {"followwall_d", "", &M::followwall_d, "m", 0.01, 100,
     "distance followwall() keeps when none is given"},
    {"bs_security", "", &M::bs_security, "m", 0, 100,
     "security distance of the scanner: closer obstacles stop the robot"},
    {"link_distance", "", &M::link_distance, "m", 0, 100,
     "distance left when a running movement links to the next queued one"},
    {"pose_tolerance", "", &M::pose_tolerance, "m", 0.001, 100,
     "two poses within this distance are `==`"},
    {"approach_d", "", &M::approach_d, "m", 0, 100,
     "distance approach() stops from its target when none is given"},
    {"max_accel", "", &M::max_accel, "m/s²", 0.01, 100,
     "largest acceleration and deceleration; every halt is a ramp within it"},
    {"steering_lag", "", &M::steering_lag, "s", 0, 10,
     "time constant of the steering's first-order lag (simulator)"},
    {"scanner_range", "", &M::scanner_range, "m", 0.1, 1000,
     "range of the laser scanner (simulator)"},
    {"scanner_noise", "", &M::scanner_noise, "m", 0, 10,
     "standard deviation of a scanner reading (simulator)"},
    {"low_battery", "lowbattery", &M::low_battery, "V", 0, 1000,
     "battery voltage below which tasks should recharge (`If(Battery<lowbattery)`)"},
    {"body_roll_min", "", &M::body_roll_min, "deg", -90, 90, "smallest roll bodypose(r=…) may ask"},
    {"body_roll_max", "", &M::body_roll_max, "deg", -90, 90, "largest roll bodypose(r=…) may ask"},
    {"body_pitch_min", "", &M::body_pitch_min, "deg", -90, 90,
     "smallest pitch bodypose(p=…) may ask"},
    {"body_pitch_max", "", &M::body_pitch_max, "deg", -90, 90,
     "largest pitch bodypose(p=…) may ask"},
    {"clearance_min", "", &M::clearance_min, "m", 0, 10,
     "smallest road clearance bodypose(rc=…) may ask"},
    {"clearance_max", "", &M::clearance_max, "m", 0, 10,
     "largest road clearance bodypose(rc=…) may ask"},
    {"stall_timeout", "", &M::stall_timeout, "s", 0.1, 86400,
     "a movement held longer than this (obstacle avoidance, a missing reading) fails with a note"},
    {"sensor_timeout", "", &M::sensor_timeout, "s", 0.05, 10,
     "no odometry or scan for this long stops a real robot (ROS 2 bus)"},
    {"field", "", &M::field, "", 0, 1,
     "the protective field: 1 on, 0 off (only the model file can turn it off)"},
    {"field_margin", "", &M::field_margin, "m", 0.02, 1,
     "what the protective field leaves between the body and an obstacle at a stop"},
    {"field_side", "", &M::field_side, "m", 0, 0.5,
     "the protective field's widening of the footprint on each side"},
    {"field_reaction", "", &M::field_reaction, "s", 0.05, 2,
     "the protective field's reaction time (a scan period and a tick) in the stopping distance"},
    {"field_hold", "", &M::field_hold, "s", 0, 60,
     "how long the way must be clear before motion resumes after a protective-field stop"},
};

// The simulator's vehicle geometry (simulator/vehicle.cpp reads these names).
constexpr OptionalParameterSpec kOptionalParameters[] = {
    {"wheelbase", "m", 0.01, 100, "0.65 × robot_length",
     "front_steered: rear axle to front wheel (simulator)"},
    {"articulation", "m", 0.01, 100, "0.25 × robot_length",
     "articulated: joint to each axle (simulator)"},
    {"track", "m", 0.01, 100, "0.8 × robot_width", "distance of the odometry wheels (simulator)"},
    {"footprint_offset", "m", -100, 100, "by vehicle: 0.3 × length, −articulation, 0",
     "footprint centre ahead of the reference point (simulator)"},
    {"max_decel", "m/s²", 0.01, 100, "1.5 × max_accel", "braking limit (simulator)"},
};

template <typename Map>
std::optional<double> Lookup(const Map& map, std::string_view name) {
  auto it = map.find(AsciiLower(name));
  if (it == map.end()) return std::nullopt;
  return it->second;
}

// 64-bit FNV-1a.
uint64_t Fnv1a(std::string_view text) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}

void FormatRows(std::string& out, const std::map<std::string, double>& map, bool skip_known) {
  for (const auto& [name, value] : map) {
    if (!skip_known || !FindKnownParameter(name)) out += fmt::format("{} {}\n", name, value);
  }
}

}  // namespace

std::string_view DeviceKindName(DeviceKind k) {
  return NameIn(kDeviceKindNames, k);
}

std::string_view VehicleKindName(VehicleKind k) {
  return NameIn(kVehicleKindNames, k);
}

std::span<const ParameterSpec> KnownParameters() {
  return kParameters;
}

const ParameterSpec* FindKnownParameter(std::string_view name) {
  std::string n = AsciiLower(name);
  for (const auto& p : kParameters) {
    if (p.name == n || (!p.alias.empty() && p.alias == n)) return &p;
  }
  return nullptr;
}

std::span<const OptionalParameterSpec> OptionalParameters() {
  return kOptionalParameters;
}

const OptionalParameterSpec* FindOptionalParameter(std::string_view name) {
  std::string n = AsciiLower(name);
  for (const auto& p : kOptionalParameters) {
    if (p.name == n) return &p;
  }
  return nullptr;
}

const DeviceSpec* RobotModel::FindDevice(std::string_view n) const {
  std::string key = AsciiLower(n);
  for (const auto& d : devices) {
    if (d.name == key) return &d;
  }
  return nullptr;
}

const DeviceSpec* RobotModel::FindDeviceById(int id) const {
  for (const auto& d : devices) {
    if (d.id == id) return &d;
  }
  return nullptr;
}

const ObjectSpec* RobotModel::FindObject(std::string_view n) const {
  std::string key = AsciiLower(n);
  for (const auto& o : objects) {
    if (o.name == key) return &o;
  }
  return nullptr;
}

std::optional<double> RobotModel::FindIdentifier(std::string_view n) const {
  return Lookup(identifiers, n);
}

std::optional<double> RobotModel::FindParameter(std::string_view n) const {
  if (auto v = Lookup(parameters, n)) return v;
  if (const ParameterSpec* spec = FindKnownParameter(n)) return this->*spec->field;
  return std::nullopt;
}

std::string FormatRobotModel(const RobotModel& m) {
  std::string out =
      fmt::format("[ROBOT]\nname {}\nvehicle {}\n", m.name, VehicleKindName(m.vehicle));
  std::vector<const DeviceSpec*> devices;
  for (const auto& d : m.devices) devices.push_back(&d);
  std::sort(devices.begin(), devices.end(), [](auto* a, auto* b) { return a->name < b->name; });
  out += "[SENSORSANDACTUATORS]\n";
  for (const auto* d : devices) {
    out += fmt::format("{} {} {} {} {}", d->name, d->id, d->min, d->max, d->count);
    out += d->kind == DeviceKind::Any ? "\n" : fmt::format(" {}\n", DeviceKindName(d->kind));
  }
  std::vector<const ObjectSpec*> objects;
  for (const auto& o : m.objects) objects.push_back(&o);
  std::sort(objects.begin(), objects.end(), [](auto* a, auto* b) { return a->name < b->name; });
  out += "[OBJECTS]\n";
  for (const auto* o : objects) out += fmt::format("{} {}\n", o->name, fmt::join(o->params, " "));
  out += "[COLORS]\n";
  FormatRows(out, m.colors, false);
  out += "[IDENTIFIERS]\n";
  FormatRows(out, m.identifiers, false);
  out += "[PARAMETERS]\n";
  for (const auto& p : kParameters) out += fmt::format("{} {}\n", p.name, m.*p.field);
  FormatRows(out, m.parameters, true);
  out += "[END]\n";
  return out;
}

uint64_t RobotModel::Fingerprint() const {
  return Fnv1a(FormatRobotModel(*this));
}

std::vector<std::string_view> BundledRobotNames() {
  std::vector<std::string_view> out;
  for (const auto& [name, text] : kBundledModels) out.push_back(name);
  return out;
}

std::optional<std::string_view> BundledRobotText(std::string_view name) {
  std::string key = AsciiLower(name);
  for (const auto& [stem, text] : kBundledModels) {
    if (AsciiLower(stem) == key) return text;
  }
  return std::nullopt;
}

const RobotModel& DefaultRobotModel() {
  static const RobotModel model = [] {
    RobotModel m;
    if (auto text = BundledRobotText(kDefaultRobot)) {
      SourceManager sm;
      DiagnosticEngine diags;
      m = ParseRobotModel(
          sm, sm.Add("<bundled>/" + std::string(kDefaultRobot) + ".ini", std::string(*text)),
          diags);
    }
    m.source = "built-in";
    return m;
  }();
  return model;
}

const RobotModel& ConservativeRobotModel() {
  static const RobotModel model = [] {
    RobotModel m = DefaultRobotModel();
    m.name = "defaults";
    m.source = "built-in (degraded)";
    m.degraded = true;
    m.max_speed = limits::kDegradedMaxSpeed;
    m.default_speed = std::min(m.default_speed, 0.1);
    m.max_curvature = std::min(m.max_curvature, 1.0);
    for (auto [key, value] :
         {std::pair{"max_speed", m.max_speed}, std::pair{"default_speed", m.default_speed},
          std::pair{"max_curvature", m.max_curvature}}) {
      m.parameters[key] = value;
    }
    return m;
  }();
  return model;
}

std::optional<RobotModel> LoadRobotModel(std::string_view name_or_file, SourceManager& sm,
                                         DiagnosticEngine& diags) {
  if (auto text = BundledRobotText(name_or_file)) {
    FileId f = sm.Add("<bundled>/" + AsciiLower(name_or_file) + ".ini", std::string(*text));
    return ParseRobotModel(sm, f, diags);
  }
  bool path = name_or_file.find_first_of("/.") != std::string_view::npos;
  if (!path) {
    std::string names;
    for (auto n : BundledRobotNames())
      names += (names.empty() ? "`" : ", `") + std::string(n) + "`";
    diags.Emit(DiagId::ModelUnknownRobot, SourceRange{}, name_or_file, names);
    return std::nullopt;
  }
  auto text = ReadFile(std::string(name_or_file));
  if (!text) {
    diags.Emit(DiagId::ModelFileMissing, SourceRange{}, name_or_file, text.error(),
               limits::kDegradedMaxSpeed);
    return ConservativeRobotModel();
  }
  FileId f = sm.Add(std::string(name_or_file), std::move(*text));
  return ParseRobotModel(sm, f, diags);
}

}  // namespace ilmr
