// Path files (path_files.h).
#include "tools/run/path_files.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <system_error>

#include "grammar/diagnostics.h"
#include "grammar/limits.h"

namespace ilmr::tools {
namespace {

namespace fs = std::filesystem;
constexpr int kPathFileVersion = 1;

// A name the folder can hold as one file: ILMR's identifiers are letters,
// digits and `_`; anything else (a separator, a leading dot) is refused.
bool SafeName(const std::string& name) {
  if (name.empty() || name.size() > 200 || name[0] == '.') return false;
  for (const char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c)) == 0 && c != '_' && c != '-') return false;
  }
  return true;
}

}  // namespace

std::string PathFiles::FileOf(const std::string& name) const {
  return (fs::path(folder_) / (name + ".path")).string();
}

Result<std::string> PathFiles::Keep(const std::string& name, const runtime::StoredPath& path) {
  if (!SafeName(name)) return Error{fmt::format("`{}` cannot name a file", name)};
  if (path.points.size() > kMaxPathFilePoints) {
    return Error{fmt::format("{} points, more than the {} a path file may hold", path.points.size(),
                             kMaxPathFilePoints)};
  }
  std::error_code ec;
  fs::create_directories(folder_, ec);
  if (ec) return Error{fmt::format("cannot make the paths folder `{}`: {}", folder_, ec.message())};
  nlohmann::json j;
  j["ilmr_path"] = kPathFileVersion;
  j["name"] = name;
  nlohmann::json points = nlohmann::json::array(), travel = nlohmann::json::array();
  for (const motion::Point2& p : path.points) points.push_back({p.x, p.y});
  for (const motion::RecordedTravel& t : path.travel) travel.push_back({t.h, t.dir});
  j["points"] = std::move(points);
  j["travel"] = std::move(travel);
  // Written beside it under this process's name, then renamed over it.
  const std::string file = FileOf(name), part = fmt::format("{}.part.{}", file, getpid());
  {
    std::ofstream out(part, std::ios::binary | std::ios::trunc);
    out << j.dump() << '\n';
    out.flush();
    if (!out) {
      fs::remove(part, ec);
      return Error{fmt::format("cannot write `{}`", part)};
    }
  }
  fs::rename(part, file, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(part, ignored);
    return Error{fmt::format("cannot write `{}`: {}", file, ec.message())};
  }
  return file;
}

Result<std::optional<runtime::StoredPath>> PathFiles::Load(const std::string& name) {
  if (!SafeName(name)) return std::optional<runtime::StoredPath>{};
  const std::string file = FileOf(name);
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::optional<runtime::StoredPath>{};
  auto text = ReadFile(file);
  if (!text) return RunError(DiagId::RunPathFileInvalid, file, text.error());
  auto path = ParsePathFile(*text);
  if (!path) return RunError(DiagId::RunPathFileInvalid, file, path.error());
  return std::optional<runtime::StoredPath>{std::move(*path)};
}

Result<runtime::StoredPath> ParsePathFile(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  // Each field is type-checked before it is read (get() throws on another
  // type, and the file may hold anything).
  if (!j.is_object()) return Error{"not a JSON object"};
  const auto version = j.find("ilmr_path");
  if (version == j.end() || !version->is_number_integer() ||
      version->get<int64_t>() != kPathFileVersion) {
    return Error{
        fmt::format("no \"ilmr_path\": {} (not a path file of this version)", kPathFileVersion)};
  }
  const auto points = j.find("points"), travel = j.find("travel");
  if (points == j.end() || !points->is_array()) return Error{"\"points\" is not an array"};
  if (travel != j.end() && !travel->is_array()) return Error{"\"travel\" is not an array"};
  if (points->size() > kMaxPathFilePoints) {
    return Error{fmt::format("{} points, more than the {} a path may have", points->size(),
                             kMaxPathFilePoints)};
  }
  runtime::StoredPath out;
  auto pair = [](const nlohmann::json& e, double* a, double* b) {
    if (!e.is_array() || e.size() != 2 || !e[0].is_number() || !e[1].is_number()) return false;
    *a = e[0].get<double>();
    *b = e[1].get<double>();
    return std::isfinite(*a) && std::isfinite(*b);
  };
  for (size_t i = 0; i < points->size(); ++i) {
    motion::Point2 p;
    if (!pair((*points)[i], &p.x, &p.y)) {
      return Error{fmt::format("point {} is not a pair of finite numbers [x, y]", i)};
    }
    out.points.push_back(p);
  }
  if (out.points.size() < 2) return Error{"a path needs at least two points"};
  if (travel != j.end() && !travel->empty()) {
    if (travel->size() != out.points.size()) {
      return Error{fmt::format("\"travel\" has {} entries for {} points", travel->size(),
                               out.points.size())};
    }
    for (size_t i = 0; i < travel->size(); ++i) {
      double h = 0, dir = 0;
      if (!pair((*travel)[i], &h, &dir) || (dir != 1 && dir != -1)) {
        return Error{fmt::format("travel {} is not [heading, 1 or -1]", i)};
      }
      out.travel.push_back({h, static_cast<int>(dir)});
    }
  }
  return out;
}

}  // namespace ilmr::tools
