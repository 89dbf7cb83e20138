// ilmr-mcp's resources and its prompt (server.h). Everything is made from
// the project's own tables and files when it is read, so it is what the
// checker and the simulator use: the command catalog (ilmr::CommandReference,
// the generator of docs/LANGUAGE.md's reference), the bundled robot models
// and worlds (their loaders), the world plots (the simulator's SvgPlot, as
// in docs/worlds/), the skill folder the tools load.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "grammar/catalog_reference.h"
#include "grammar/command_catalog.h"
#include "grammar/files.h"
#include "grammar/geometry.h"
#include "grammar/limits.h"
#include "grammar/result.h"
#include "model/robot_model.h"
#include "simulator/svg.h"
#include "simulator/world.h"
#include "tools/mcp/server.h"

namespace ilmr::mcp {
namespace {

std::string Join(const std::vector<std::string_view>& names) {
  std::string out;
  for (std::string_view n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

double Round(double v, double unit = 1e-4) {
  return std::isfinite(v) ? std::round(v / unit) * unit : 0;
}

std::string ReadOr(const std::string& path) {
  auto text = ReadFile(path);
  return text ? *text : fmt::format("(cannot read `{}`: {})", path, text.error());
}

// A `## Title` section of a markdown text, up to the next `## `.
std::string Section(const std::string& text, std::string_view title) {
  const std::string head = "\n## " + std::string(title) + "\n";
  size_t at = text.find(head);
  if (at == std::string::npos) return {};
  size_t end = text.find("\n## ", at + head.size());
  return text.substr(at + 1, end == std::string::npos ? std::string::npos : end - at - 1);
}

}  // namespace

json RobotJson(std::string_view name) {
  SourceManager sm;
  DiagnosticEngine diags;
  auto m = LoadRobotModel(name, sm, diags);
  if (!m) return nullptr;
  json devices = json::array();
  for (const DeviceSpec& d : m->devices)
    devices.push_back({{"name", d.name},
                       {"id", d.id},
                       {"min", d.min},
                       {"max", d.max},
                       {"count", d.count},
                       {"kind", std::string(DeviceKindName(d.kind))}});
  json objects = json::array();
  for (const ObjectSpec& o : m->objects)
    objects.push_back({{"name", o.name}, {"params", o.params}});
  json params = json::object();
  for (const ParameterSpec& p : KnownParameters())
    params[std::string(p.name)] = {{"value", (*m).*(p.field)},
                                   {"unit", std::string(p.unit)},
                                   {"meaning", std::string(p.help)}};
  return {{"name", m->name},
          {"vehicle", std::string(VehicleKindName(m->vehicle))},
          {"ranges",
           {{"speed_mps", {-m->max_speed, m->max_speed}},
            {"curvature_per_m", {-m->max_curvature, m->max_curvature}},
            {"body_roll_deg", {m->body_roll_min, m->body_roll_max}},
            {"body_pitch_deg", {m->body_pitch_min, m->body_pitch_max}},
            {"clearance_m", {m->clearance_min, m->clearance_max}},
            {"heading_deg", {-180, 180}}}},
          {"default_speed_mps", m->default_speed},
          {"link_distance_m", m->link_distance},
          {"stall_timeout_s", m->stall_timeout},
          {"devices", devices},
          {"objects", objects},
          {"identifiers", m->identifiers},
          {"colors", m->colors},
          {"parameters", params},
          {"robo_ini", std::string(BundledRobotText(name).value_or(""))}};
}

json WorldJson(std::string_view name) {
  SourceManager sm;
  DiagnosticEngine diags;
  auto w = sim::LoadWorld(name, sm, diags);
  if (!w) return nullptr;
  sim::Vec2 lo, hi;
  w->Bounds(&lo, &hi);
  json doors = json::array();
  for (const sim::Door& d : w->doors)
    doors.push_back({{"name", d.name},
                     {"center", {Round(d.Center().x), Round(d.Center().y)}},
                     {"width_m", Round(d.Width())}});
  json boxes = json::array();
  for (const sim::Rect& b : w->boxes)
    boxes.push_back({{"center", {Round(b.center.x), Round(b.center.y)}},
                     {"size_m", {Round(2 * b.half_length), Round(2 * b.half_width)}}});
  json targets = json::array();
  for (const sim::Target& t : w->targets)
    targets.push_back({{"name", t.name},
                       {"color", t.color},
                       {"position", {Round(t.position.x), Round(t.position.y)}},
                       {"moving", t.speed > 0}});
  json out{{"name", w->name},
           {"start", {{"x", w->start.x}, {"y", w->start.y}, {"h_deg", w->start.h * kDegPerRad}}},
           {"bounds_m", {{"min", {Round(lo.x), Round(lo.y)}}, {"max", {Round(hi.x), Round(hi.y)}}}},
           {"walls", w->walls.size()},
           {"doors", doors},
           {"boxes", boxes},
           {"targets", targets},
           {"plot", fmt::format("ilmr://worlds/{}/plot", name)},
           {"world_file", std::string(sim::BundledWorldText(name).value_or(""))}};
  if (w->charger)
    out["charger"] = {
        {"x", w->charger->x}, {"y", w->charger->y}, {"h_deg", w->charger->h * kDegPerRad}};
  return out;
}

std::string WorldPlot(std::string_view name) {
  SourceManager sm;
  DiagnosticEngine diags;
  auto w = sim::LoadWorld(name, sm, diags);
  if (!w) return {};
  sim::SvgPlot plot(fmt::format("world {}", name));
  plot.SetWorld(*w);
  plot.AddMarker({w->start.x, w->start.y}, "start", "#2ca02c");
  return plot.Render();
}

std::string PromptRules(const std::string& data_dir) {
  const std::string language = ReadOr(data_dir + "/docs/LANGUAGE.md");
  return Section(language, "Blocks and cursors") + "\n" + Section(language, "The movement lock");
}

std::vector<Resource> MakeResources(const std::string& data_dir) {
  std::vector<Resource> out;
  out.push_back({"ilmr://language", "language", "The ILMR language reference",
                 "docs/LANGUAGE.md: blocks and cursors, the movement lock, variables, if/while, "
                 "stopping, skills, limits, and the command reference generated from the catalog",
                 "text/markdown", [data_dir] { return ReadOr(data_dir + "/docs/LANGUAGE.md"); }});
  out.push_back({"ilmr://catalog", "catalog", "ILMR command catalog",
                 "Every command with its forms, argument ranges, what it writes when bound and an "
                 "example; generated from the catalog the checker uses",
                 "text/markdown", [] { return ilmr::CommandReference(); }});
  for (std::string_view r : BundledRobotNames()) {
    std::string name(r);
    out.push_back({"ilmr://robots/" + name, "robot-" + name, "Robot model " + name,
                   "The " + name +
                       " robot model: the ranges the checker enforces (speed, curvature, body "
                       "pose, actuators), its sensors and actuators, objects, identifiers, "
                       "parameters and ROBO.INI text",
                   "application/json", [name] { return RobotJson(name).dump(2); }});
  }
  for (std::string_view w : sim::BundledWorldNames()) {
    std::string name(w);
    out.push_back({"ilmr://worlds/" + name, "world-" + name, "World " + name,
                   "The simulator's " + name +
                       " world: start pose, extent, doors, boxes, targets, charger and its .world "
                       "text; the plot is ilmr://worlds/" +
                       name + "/plot",
                   "application/json", [name] { return WorldJson(name).dump(2); }});
    out.push_back({"ilmr://worlds/" + name + "/plot", "world-" + name + "-plot",
                   "Plot of world " + name,
                   "SVG plot of the " + name + " world (walls, doors, boxes, targets, start)",
                   "image/svg+xml", [name] { return WorldPlot(name); }, true});
  }
  const std::string skills_dir = data_dir + "/stdlib_skills";
  out.push_back({"ilmr://skills", "skills", "The skill library",
                 "stdlib_skills/: the skills every task may call, with what each does",
                 "text/markdown", [skills_dir] { return ReadOr(skills_dir + "/README.md"); }});
  std::vector<std::string> files;
  if (auto listed = FilesIn(skills_dir, ".ilmr")) {
    for (const std::string& p : *listed) files.push_back(std::filesystem::path(p).stem().string());
  }
  for (const std::string& f : files) {
    const std::string path = skills_dir + "/" + f + ".ilmr";
    out.push_back({"ilmr://skills/" + f, "skill-" + f, "Skill " + f,
                   "The skill file stdlib_skills/" + f + ".ilmr", "text/plain",
                   [path] { return ReadOr(path); }});
  }
  return out;
}

// ---- the prompt --------------------------------------------------------------

json PromptList() {
  return json::array(
      {{{"name", "write_task"},
        {"title", "Write an ILMR task for this robot and world"},
        {"description",
         "Asks for an ILMR task that carries out an order in English on a bundled robot in a "
         "bundled world; carries the command catalog, the rules of blocks and the movement lock, "
         "the robot's ranges and the world, and the check → simulate → drive workflow"},
        {"arguments",
         json::array(
             {{{"name", "order"},
               {"description", "what the robot should do, in English"},
               {"required", true}},
              {{"name", "robot"},
               {"description", "bundled robot: " + Join(BundledRobotNames()) + " (default moro)"},
               {"required", false}},
              {{"name", "world"},
               {"description",
                "bundled world: " + Join(sim::BundledWorldNames()) + " (default open)"},
               {"required", false}}})}}});
}

std::optional<json> PromptGet(const std::string& name, const json& args,
                              const std::string& data_dir, std::string& error) {
  if (name != "write_task") return std::nullopt;
  auto arg = [&](const char* key, std::string_view fallback) -> std::string {
    if (!args.contains(key)) return std::string(fallback);
    if (!args[key].is_string()) {
      error = fmt::format("`{}` must be a string", key);
      return std::string(fallback);
    }
    return args[key].get<std::string>();
  };
  const std::string order = arg("order", "");
  const std::string robot = arg("robot", kDefaultRobot);
  const std::string world = arg("world", sim::kDefaultWorld);
  if (!error.empty()) return std::nullopt;
  if (order.empty())
    return error = "write_task needs `order`: what the robot should do", std::nullopt;
  if (order.size() > limits::kMaxLineBytes)
    return error = fmt::format("`order` is {} bytes long; the limit is {}", order.size(),
                               limits::kMaxLineBytes),
           std::nullopt;
  json rj = RobotJson(robot);
  if (rj.is_null() || !BundledRobotText(robot))
    return error = fmt::format("unknown robot `{}`; bundled robots are {}", robot,
                               Join(BundledRobotNames())),
           std::nullopt;
  json wj = WorldJson(world);
  if (wj.is_null() || !sim::BundledWorldText(world))
    return error = fmt::format("unknown world `{}`; bundled worlds are {}", world,
                               Join(sim::BundledWorldNames())),
           std::nullopt;
  rj.erase("robo_ini");
  rj.erase("parameters");
  std::string text = fmt::format(
      "Write an ILMR task for the robot `{robot}` in the world `{world}` that does this:\n\n"
      "    {order}\n\n"
      "Answer with the task text only. Start it with the comment lines `// robot: {robot}` and "
      "`// world: {world}`. Then:\n"
      "1. check it with the tool check_task (robot `{robot}`) and fix every error it reports "
      "(each has an id, a range and often a fix-it; explain_diagnostic explains an id);\n"
      "2. run it with simulate_task (robot `{robot}`, world `{world}`) and read the outcome, the "
      "figures and the plot; a stalled or failed run says why;\n"
      "3. only then drive the robot: start_session, feed the lines, watch status and the "
      "events; stop halts the robot in a controlled way.\n\n"
      "# The rules of blocks and the movement lock (docs/LANGUAGE.md)\n\n{rules}\n"
      "# The robot `{robot}`: its ranges (the checker refuses anything outside them)\n\n"
      "```json\n{robot_json}\n```\n\n"
      "# The world `{world}`\n\n```json\n{world_summary}\n```\n\n"
      "# The command catalog\n\n{catalog}\n",
      fmt::arg("robot", robot), fmt::arg("world", world), fmt::arg("order", order),
      fmt::arg("rules", PromptRules(data_dir)), fmt::arg("robot_json", rj.dump(2)),
      fmt::arg("world_summary",
               [&] {
                 json w = wj;
                 w.erase("world_file");
                 return w.dump(2);
               }()),
      fmt::arg("catalog", ilmr::CommandReference()));
  return json{{"description", fmt::format("An ILMR task for {} in {}: {}", robot, world, order)},
              {"messages",
               json::array({{{"role", "user"}, {"content", {{"type", "text"}, {"text", text}}}}})}};
}

}  // namespace ilmr::mcp
