// The map_server reader (see occupancy_map.h): a line-based reader of the
// YAML subset map_server writes, a PGM parser, and the grid's walls.
#include "simulator/occupancy_map.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "grammar/limits.h"
#include "grammar/result.h"
#include "simulator/limits.h"

namespace ilmr::sim {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

std::optional<double> ToDouble(std::string_view t) {
  t = Trim(t);
  double v = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

struct YamlValue {
  std::string text;
  SourceRange range;
};

// Reads the file into a sized string, refusing oversized files before
// reading them.
Result<std::string> ReadBounded(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return Error{ec.message()};
  if (size > limits::kMaxMapFileBytes) {
    return Error{fmt::format("{} bytes; the limit is {}", size, limits::kMaxMapFileBytes)};
  }
  return ReadFile(path);
}

// `key: value` lines; `#` comments; quotes around values are dropped.
std::optional<std::map<std::string, YamlValue>> ParseYaml(const SourceManager& sm, FileId file,
                                                          DiagnosticEngine& diags) {
  const SourceFile& f = sm.File(file);
  std::map<std::string, YamlValue> out;
  bool ok = true;
  for (uint32_t line = 1; line <= f.LineCount(); ++line) {
    std::string_view text = f.LineText(line);
    const uint32_t start = f.LineStart(line);
    size_t hash = std::string_view::npos;
    bool quoted = false;
    for (size_t i = 0; i < text.size(); ++i) {
      if (text[i] == '"' || text[i] == '\'') quoted = !quoted;
      if (text[i] == '#' && !quoted) {
        hash = i;
        break;
      }
    }
    if (hash != std::string_view::npos) text = text.substr(0, hash);
    if (Trim(text).empty()) continue;
    const SourceRange range{file, start, start + static_cast<uint32_t>(text.size())};
    const size_t colon = text.find(':');
    if (colon == std::string_view::npos || Trim(text.substr(0, colon)).empty()) {
      diags.Emit(DiagId::WorldMapBadLine, range, Trim(text));
      ok = false;
      continue;
    }
    std::string key(Trim(text.substr(0, colon)));
    std::string_view value = Trim(text.substr(colon + 1));
    if (value.size() >= 2 && (value.front() == '"' || value.front() == '\'') &&
        value.back() == value.front()) {
      value = value.substr(1, value.size() - 2);
    }
    out[key] = {std::string(value), range};
  }
  if (!ok) return std::nullopt;
  return out;
}

}  // namespace

Vec2 OccupancyGrid::Corner(double col, double row) const {
  const double x = col * resolution, y = row * resolution;
  const double c = std::cos(origin_yaw), s = std::sin(origin_yaw);
  return {origin_x + c * x - s * y, origin_y + s * x + c * y};
}

bool OccupancyGrid::CellOf(Vec2 p, int* col, int* row) const {
  const double dx = p.x - origin_x, dy = p.y - origin_y;
  const double c = std::cos(origin_yaw), s = std::sin(origin_yaw);
  const double x = (c * dx + s * dy) / resolution, y = (-s * dx + c * dy) / resolution;
  if (!(x >= 0 && y >= 0 && x < width && y < height)) return false;
  *col = static_cast<int>(x);
  *row = static_cast<int>(y);
  return true;
}

std::optional<PgmImage> ParsePgm(const SourceManager& sm, FileId image, DiagnosticEngine& diags) {
  const std::string_view t = sm.File(image).Text();
  size_t i = 0;
  auto fail = [&](std::string what) {
    const auto at = static_cast<uint32_t>(std::min(i, t.size()));
    diags.Emit(DiagId::WorldMapBadPgm, SourceRange{image, at, at}, what);
    return std::nullopt;
  };
  // Whitespace and `#` comments between header fields.
  auto skip = [&] {
    while (i < t.size()) {
      if (t[i] == '#') {
        while (i < t.size() && t[i] != '\n') ++i;
      } else if (std::isspace(static_cast<unsigned char>(t[i]))) {
        ++i;
      } else {
        break;
      }
    }
  };
  auto number = [&](long long max, long long* out) {
    skip();
    const size_t b = i;
    while (i < t.size() && t[i] >= '0' && t[i] <= '9' && i - b < 12) ++i;
    if (i == b) return false;
    long long v = 0;
    std::from_chars(t.data() + b, t.data() + i, v);
    if (v > max) return false;
    *out = v;
    return true;
  };
  if (t.size() < 2 || t[0] != 'P' || (t[1] != '5' && t[1] != '2')) {
    if (t.size() >= 4 && static_cast<unsigned char>(t[0]) == 0x89 && t.substr(1, 3) == "PNG") {
      return fail(
          "this is a PNG image; only PGM (P5 or P2) is read — convert it, e.g. `convert "
          "map.png map.pgm`");
    }
    return fail("expected the magic `P5` (binary) or `P2` (text) at the start");
  }
  const bool binary = t[1] == '5';
  i = 2;
  long long w = 0, h = 0, maxval = 0;
  if (!number(1 << 20, &w) || w <= 0) return fail("expected a positive width");
  if (!number(1 << 20, &h) || h <= 0) return fail("expected a positive height");
  const auto cells = static_cast<size_t>(w) * static_cast<size_t>(h);
  if (cells > limits::kMaxMapCells) {
    diags.Emit(DiagId::WorldMapTooLarge, SourceRange{image, 0, 2}, cells, limits::kMaxMapCells);
    return std::nullopt;
  }
  if (!number(65535, &maxval) || maxval <= 0) return fail("expected a maxval of 1…65535");
  PgmImage img;
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.maxval = static_cast<int>(maxval);
  img.pixels.resize(cells);
  if (binary) {
    if (i >= t.size() || !std::isspace(static_cast<unsigned char>(t[i]))) {
      return fail("expected one whitespace byte before the pixels");
    }
    ++i;
    const size_t bytes = maxval > 255 ? 2 : 1;
    if (t.size() - i < cells * bytes) {
      return fail(fmt::format("the image has {} bytes of pixels; {} x {} needs {}", t.size() - i, w,
                              h, cells * bytes));
    }
    for (size_t k = 0; k < cells; ++k) {
      const auto hi = static_cast<unsigned char>(t[i + k * bytes]);
      uint16_t v = hi;
      if (bytes == 2)
        v = static_cast<uint16_t>(hi << 8 | static_cast<unsigned char>(t[i + k * 2 + 1]));
      if (v > maxval) return fail(fmt::format("pixel {} is {}, above maxval {}", k, v, maxval));
      img.pixels[k] = v;
    }
    return img;
  }
  for (size_t k = 0; k < cells; ++k) {
    long long v = 0;
    if (!number(maxval, &v)) {
      return fail(fmt::format("expected pixel {} of {} (0…{})", k + 1, cells, maxval));
    }
    img.pixels[k] = static_cast<uint16_t>(v);
  }
  return img;
}

std::optional<OccupancyGrid> LoadOccupancyMap(const std::string& yaml_path, SourceManager& sm,
                                              DiagnosticEngine& diags) {
  Result<std::string> text = ReadBounded(yaml_path);
  if (!text) {
    diags.Emit(DiagId::WorldFileMissing, SourceRange{}, yaml_path, text.error());
    return std::nullopt;
  }
  const FileId yaml = sm.Add(yaml_path, std::move(*text));
  auto keys = ParseYaml(sm, yaml, diags);
  if (!keys) return std::nullopt;
  const SourceRange whole{yaml, 0, 0};
  for (const char* k : {"image", "resolution", "origin"}) {
    if (!keys->count(k)) {
      diags.Emit(DiagId::WorldMapMissingKey, whole, k);
      return std::nullopt;
    }
  }
  OccupancyGrid g;
  const YamlValue& res = keys->at("resolution");
  auto r = ToDouble(res.text);
  if (!r || *r <= 0 || *r > 100) {
    diags.Emit(DiagId::WorldMapBadValue, res.range, "resolution", res.text,
               "metres per cell, above 0 and at most 100");
    return std::nullopt;
  }
  g.resolution = *r;
  // origin: [x, y, yaw]
  const YamlValue& org = keys->at("origin");
  std::string_view o = Trim(org.text);
  std::vector<double> ov;
  if (o.size() >= 2 && o.front() == '[' && o.back() == ']') {
    o = o.substr(1, o.size() - 2);
    size_t b = 0;
    while (b <= o.size()) {
      size_t e = o.find(',', b);
      if (e == std::string_view::npos) e = o.size();
      auto v = ToDouble(o.substr(b, e - b));
      if (!v) break;
      ov.push_back(*v);
      b = e + 1;
    }
  }
  if (ov.size() != 3) {
    diags.Emit(DiagId::WorldMapBadValue, org.range, "origin", org.text,
               "`[x, y, yaw]` with three finite numbers");
    return std::nullopt;
  }
  g.origin_x = ov[0], g.origin_y = ov[1], g.origin_yaw = ov[2];
  auto number_key = [&](const char* key, double fallback, double lo, double hi,
                        std::string_view expect, double* out) {
    auto it = keys->find(key);
    *out = fallback;
    if (it == keys->end()) return true;
    auto v = ToDouble(it->second.text);
    if (!v || *v < lo || *v > hi) {
      diags.Emit(DiagId::WorldMapBadValue, it->second.range, key, it->second.text, expect);
      return false;
    }
    *out = *v;
    return true;
  };
  double negate = 0, occupied = 0.65, free_t = 0.196;
  if (!number_key("negate", 0, 0, 1, "0 or 1", &negate) ||
      !number_key("occupied_thresh", 0.65, 0, 1, "a number in 0…1", &occupied) ||
      !number_key("free_thresh", 0.196, 0, 1, "a number in 0…1", &free_t)) {
    return std::nullopt;
  }
  if (negate != 0 && negate != 1) {
    const YamlValue& v = keys->at("negate");
    diags.Emit(DiagId::WorldMapBadValue, v.range, "negate", v.text, "0 or 1");
    return std::nullopt;
  }
  std::string mode = "trinary";
  if (auto it = keys->find("mode"); it != keys->end()) {
    mode = it->second.text;
    if (mode != "trinary" && mode != "scale" && mode != "raw") {
      diags.Emit(DiagId::WorldMapBadValue, it->second.range, "mode", mode,
                 "`trinary`, `scale` or `raw`");
      return std::nullopt;
    }
  }
  const YamlValue& img_key = keys->at("image");
  std::filesystem::path img_path(img_key.text);
  if (img_path.is_relative()) img_path = std::filesystem::path(yaml_path).parent_path() / img_path;
  Result<std::string> img_text = ReadBounded(img_path.string());
  if (!img_text) {
    diags.Emit(DiagId::WorldMapImage, img_key.range, img_path.string(), img_text.error());
    return std::nullopt;
  }
  const FileId image = sm.Add(img_path.string(), std::move(*img_text));
  auto img = ParsePgm(sm, image, diags);
  if (!img) return std::nullopt;
  g.width = img->width;
  g.height = img->height;
  g.cells.assign(img->pixels.size(), OccupancyGrid::kUnknown);
  for (int row = 0; row < g.height; ++row) {
    for (int col = 0; col < g.width; ++col) {
      const uint16_t v =
          img->pixels[static_cast<size_t>(g.height - 1 - row) * static_cast<size_t>(g.width) +
                      static_cast<size_t>(col)];
      double p = 0;
      if (mode == "raw") {
        p = v / 100.0;
      } else {
        const double f = static_cast<double>(v) / img->maxval;
        p = negate != 0 ? f : 1 - f;
      }
      uint8_t c = OccupancyGrid::kUnknown;
      if (p > occupied)
        c = OccupancyGrid::kOccupied;
      else if (p < free_t)
        c = OccupancyGrid::kFree;
      g.cells[static_cast<size_t>(row) * static_cast<size_t>(g.width) + static_cast<size_t>(col)] =
          c;
    }
  }
  return g;
}

std::vector<Segment> GridWalls(const OccupancyGrid& g, DiagnosticEngine& diags, SourceRange where) {
  std::vector<Segment> out;
  size_t total = 0;
  auto occ = [&](int col, int row) {
    return col >= 0 && row >= 0 && col < g.width && row < g.height &&
           g.At(col, row) == OccupancyGrid::kOccupied;
  };
  auto emit = [&](Vec2 a, Vec2 b) {
    ++total;
    if (out.size() < limits::kMaxMapSegments) out.push_back({a, b});
  };
  // Horizontal edges: the line y = row between cells (col, row − 1) and
  // (col, row), for each side an occupied cell faces a non-occupied one;
  // consecutive edges of the same kind merge.
  for (int row = 0; row <= g.height; ++row) {
    int run = -1;
    int kind = 0;
    for (int col = 0; col <= g.width; ++col) {
      int k = 0;
      if (col < g.width) {
        const bool below = occ(col, row - 1), above = occ(col, row);
        k = below == above ? 0 : (below ? 1 : 2);
      }
      if (k != kind) {
        if (kind != 0) emit(g.Corner(run, row), g.Corner(col, row));
        run = col;
        kind = k;
      }
    }
  }
  for (int col = 0; col <= g.width; ++col) {
    int run = -1;
    int kind = 0;
    for (int row = 0; row <= g.height; ++row) {
      int k = 0;
      if (row < g.height) {
        const bool left = occ(col - 1, row), right = occ(col, row);
        k = left == right ? 0 : (left ? 1 : 2);
      }
      if (k != kind) {
        if (kind != 0) emit(g.Corner(col, run), g.Corner(col, row));
        run = row;
        kind = k;
      }
    }
  }
  if (total > out.size()) {
    diags.Emit(DiagId::WorldMapTooManyWalls, where, total, limits::kMaxMapSegments);
  }
  return out;
}

}  // namespace ilmr::sim
