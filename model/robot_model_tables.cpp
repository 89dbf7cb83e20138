// The robot model's tables and everything around the parser: the key table
// (one row each: field, unit, range, what a bad entry becomes, meaning), kind names,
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

constexpr OnBad kCons = OnBad::Conservative;
constexpr OnBad kDerived = OnBad::Derived;
constexpr OnBad kRefuse = OnBad::Refuse;
constexpr double kNone = 0;  // no conservative value (OnBad::Derived, OnBad::Refuse)

// The model's key table: every [PARAMETERS] key, one row each. Ranges are
// closed; a lower bound like 0.01 stands for "positive" (a zero speed limit
// or curvature would stop the robot). `conservative` is what a bad entry
// becomes: each is at most (or, for a distance kept from obstacles, at
// least) every bundled robot's own value, so a typo can only make a robot
// slower or narrower (tests/model/fail_closed_test.cpp checks each key).
// clang-format off
constexpr ParameterSpec kKeys[] = {
    // name, alias, field, unit, min, max, on_bad, conservative, pair, derived, help
    {"max_time_to_search", "", &M::max_time_to_search, "s", 0, 3600, kCons, 5, "", "",
     "how long sensor() and findtarget() look before they fail"},
    {"default_speed", "", &M::default_speed, "m/s", 0, 10, kCons, 0.1, "", "",
     "speed of movements before any speed() command; at most max_speed"},
    {"max_speed", "", &M::max_speed, "m/s", 0.01, 10, kCons, limits::kDegradedMaxSpeed, "", "",
     "largest speed forwards or backwards; speed(v) must be within ±max_speed"},
    {"pos_interval", "", &M::pos_interval, "m", 0.01, 100, kCons, 0.2, "", "",
     "spacing of the points record() stores"},
    {"max_curvature", "", &M::max_curvature, "1/m", 0.01, 100, kCons, 0.2, "", "",
     "tightest turn, 1/(turning radius); turn(c=…) must be within ±max_curvature"},
    {"curinc", "", &M::curinc, "1/(m·s)", 0.01, 100, kCons, 0.5, "", "",
     "largest rate of change of curvature (Δc of the position controller)"},
    {"robot_length", "", &M::robot_length, "m", 0.01, 100, kRefuse, kNone, "", "",
     "length of the body"},
    {"robot_width", "", &M::robot_width, "m", 0.01, 100, kRefuse, kNone, "", "",
     "width of the body; obstacle avoidance checks 1.2 × robot_width"},
    {"followwall_d", "", &M::followwall_d, "m", 0.01, 100, kCons, 1, "", "",
     "distance followwall() keeps when none is given"},
    {"bs_security", "", &M::bs_security, "m", 0, 100, kCons, 1, "", "",
     "security distance of the scanner: closer obstacles stop the robot"},
    {"link_distance", "", &M::link_distance, "m", 0, 100, kCons, 0.3, "", "",
     "distance left when a running movement links to the next queued one"},
    {"pose_tolerance", "", &M::pose_tolerance, "m", 0.001, 100, kCons, 0.3, "", "",
     "two poses within this distance are `==`"},
    {"approach_d", "", &M::approach_d, "m", 0, 100, kCons, 0.5, "", "",
     "distance approach() stops from its target when none is given"},
    {"max_accel", "", &M::max_accel, "m/s²", 0.01, 100, kCons, 0.2, "", "",
     "largest acceleration and deceleration; every halt is a ramp within it"},
    {"steering_lag", "", &M::steering_lag, "s", 0, 10, kCons, 0.3, "", "",
     "time constant of the steering's first-order lag (simulator)"},
    {"scanner_range", "", &M::scanner_range, "m", 0.1, 1000, kCons, 10, "", "",
     "range of the laser scanner (simulator)"},
    {"scanner_noise", "", &M::scanner_noise, "m", 0, 10, kCons, 0.02, "", "",
     "standard deviation of a scanner reading (simulator)"},
    {"low_battery", "lowbattery", &M::low_battery, "V", 0, 1000, kCons, 24, "", "",
     "battery voltage below which tasks should recharge (`If(Battery<lowbattery)`)"},
    {"body_roll_min", "", &M::body_roll_min, "deg", -90, 90, kCons, 0, "body_roll_max", "",
     "smallest roll bodypose(r=…) may ask"},
    {"body_roll_max", "", &M::body_roll_max, "deg", -90, 90, kCons, 0, "body_roll_min", "",
     "largest roll bodypose(r=…) may ask"},
    {"body_pitch_min", "", &M::body_pitch_min, "deg", -90, 90, kCons, 0, "body_pitch_max", "",
     "smallest pitch bodypose(p=…) may ask"},
    {"body_pitch_max", "", &M::body_pitch_max, "deg", -90, 90, kCons, 0, "body_pitch_min", "",
     "largest pitch bodypose(p=…) may ask"},
    {"clearance_min", "", &M::clearance_min, "m", 0, 10, kCons, 0, "clearance_max", "",
     "smallest road clearance bodypose(rc=…) may ask"},
    {"clearance_max", "", &M::clearance_max, "m", 0, 10, kCons, 0, "clearance_min", "",
     "largest road clearance bodypose(rc=…) may ask"},
    {"stall_timeout", "", &M::stall_timeout, "s", 0.1, 86400, kCons, 10, "", "",
     "a movement held longer than this (obstacle avoidance, a missing reading) fails with a note"},
    {"sensor_timeout", "", &M::sensor_timeout, "s", 0.05, 10, kCons, 0.25, "", "",
     "no odometry or scan for this long stops a real robot (ROS 2 bus)"},
    // The protective field (hal/protective_field.h): a bad entry keeps it on,
    // with the wider margins and the longer hold.
    {"field", "", &M::field, "", 0, 1, kCons, 1, "", "",
     "the protective field: 1 on, 0 off (only the model file can turn it off)"},
    {"field_margin", "", &M::field_margin, "m", 0.01, 1, kCons, 0.1, "", "",
     "what the protective field leaves between the body and an obstacle at a stop"},
    {"field_side", "", &M::field_side, "m", 0, 0.5, kCons, 0.05, "", "",
     "the protective field's widening of the footprint on each side"},
    {"field_reaction", "", &M::field_reaction, "s", 0.05, 2, kCons, 0.4, "", "",
     "the protective field's reaction time (the tick and the drive's latency) in the stopping distance"},
    {"field_hold", "", &M::field_hold, "s", 0, 60, kCons, 2, "", "",
     "how long the way must be clear before motion resumes after a protective-field stop"},
    {"field_moving_speed", "", &M::field_moving_speed, "m/s", 0, 3, kCons, 1.6, "", "",
     "how fast the protective field assumes something it sees moving (a person) may come at the "
     "robot; 0: moving things count only where they stand"},
    // The simulator's vehicle geometry (simulator/vehicle.cpp reads these names).
    {"wheelbase", "", nullptr, "m", 0.01, 100, kRefuse, kNone, "", "0.65 × robot_length",
     "front_steered: rear axle to front wheel (simulator)"},
    {"articulation", "", nullptr, "m", 0.01, 100, kRefuse, kNone, "", "0.25 × robot_length",
     "articulated: joint to each axle (simulator)"},
    {"track", "", nullptr, "m", 0.01, 100, kRefuse, kNone, "", "0.8 × robot_width",
     "distance of the odometry wheels (simulator)"},
    {"footprint_offset", "", nullptr, "m", -100, 100, kRefuse, kNone, "",
     "by vehicle: 0.3 × length, −articulation, 0",
     "footprint centre ahead of the reference point (simulator)"},
    {"max_decel", "", nullptr, "m/s²", 0.01, 100, kDerived, kNone, "", "1.5 × max_accel",
     "braking limit (simulator)"},
};
// clang-format on

// The rows with a field come first.
constexpr size_t kFieldKeys = [] {
  size_t n = 0;
  while (n < std::size(kKeys) && kKeys[n].field != nullptr) ++n;
  return n;
}();
static_assert(
    [] {
      for (size_t i = kFieldKeys; i < std::size(kKeys); ++i) {
        if (kKeys[i].field != nullptr) return false;
      }
      return true;
    }(),
    "the keys with a field come first in kKeys");
static_assert(
    [] {
      for (const auto& k : kKeys) {
        if (k.on_bad == OnBad::Conservative && (k.conservative < k.min || k.conservative > k.max))
          return false;
        if (k.on_bad == OnBad::Derived && k.field != nullptr) return false;
      }
      return true;
    }(),
    "a conservative value lies inside its key's range; only optional keys are derived");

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

std::string_view OnBadName(OnBad r) {
  return NameIn(kOnBadNames, r);
}

std::span<const ParameterSpec> ModelKeys() {
  return kKeys;
}

std::span<const ParameterSpec> KnownParameters() {
  return ModelKeys().first(kFieldKeys);
}

std::span<const ParameterSpec> OptionalParameters() {
  return ModelKeys().subspan(kFieldKeys);
}

const ParameterSpec* FindModelKey(std::string_view name) {
  std::string n = AsciiLower(name);
  for (const auto& p : kKeys) {
    if (p.name == n || (!p.alias.empty() && p.alias == n)) return &p;
  }
  return nullptr;
}

const ParameterSpec* FindKnownParameter(std::string_view name) {
  const ParameterSpec* p = FindModelKey(name);
  return p != nullptr && p->field != nullptr ? p : nullptr;
}

const ParameterSpec* FindOptionalParameter(std::string_view name) {
  const ParameterSpec* p = FindModelKey(name);
  return p != nullptr && p->field == nullptr ? p : nullptr;
}

std::string ModelWhere(const RobotModel& m) {
  constexpr std::string_view kBundled = "<bundled>/";
  std::string file = m.source;
  if (file.empty()) return m.name;
  if (file.rfind(kBundled, 0) == 0) file = "model/models/" + file.substr(kBundled.size());
  return fmt::format("{} ({})", m.name, file);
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
  for (const auto& p : KnownParameters()) out += fmt::format("{} {}\n", p.name, m.*p.field);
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
    for (const auto& k : KnownParameters()) {
      if (k.on_bad != OnBad::Conservative) continue;
      m.*k.field = k.conservative;
      m.parameters[std::string(k.name)] = k.conservative;
    }
    return m;
  }();
  return model;
}

std::optional<RobotModel> LoadRobotModel(std::string_view name_or_file, SourceManager& sm,
                                         DiagnosticEngine& diags) {
  if (auto text = BundledRobotText(name_or_file)) {
    FileId f = sm.Add("<bundled>/" + AsciiLower(name_or_file) + ".ini", std::string(*text));
    RobotModel m = ParseRobotModel(sm, f, diags);
    if (m.refused) return std::nullopt;
    return m;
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
    const Diagnostic& d = diags.Emit(DiagId::ModelFileMissing, SourceRange{}, name_or_file,
                                     text.error(), limits::kDegradedMaxSpeed);
    RobotModel m = ConservativeRobotModel();
    m.reasons.push_back({0, 0, "", d.message, DiagId::ModelFileMissing});
    return m;
  }
  FileId f = sm.Add(std::string(name_or_file), std::move(*text));
  RobotModel m = ParseRobotModel(sm, f, diags);
  if (m.refused) return std::nullopt;
  return m;
}

}  // namespace ilmr
