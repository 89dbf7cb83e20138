// CSV rows of the trace (see trace.h).
#include "simulator/trace.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "grammar/geometry.h"

namespace ilmr::sim {

TraceWriter::TraceWriter(std::ostream& out, std::vector<std::string> extra_columns)
    : out_(out), extra_(extra_columns.size()) {
  std::string header;
  for (const char* c : kTraceColumns) header += (header.empty() ? "" : ",") + std::string(c);
  for (const std::string& c : extra_columns) header += "," + c;
  out_ << header << '\n';
}

void TraceWriter::Row(double t, const hal::Pose& pose, double speed, double curvature,
                      std::span<const double> extra) {
  std::string line = fmt::format("{:.3f},{:.4f},{:.4f},{:.3f},{:.4f},{:.5f}", t, pose.x, pose.y,
                                 Rad2Deg(pose.h), speed, curvature);
  for (size_t i = 0; i < extra_; ++i) {
    line += ',';
    if (i < extra.size() && std::isfinite(extra[i])) line += fmt::format("{:.4f}", extra[i]);
  }
  out_ << line << '\n';
  ++rows_;
}

std::vector<std::vector<double>> ReadTraceRows(const std::string& path) {
  std::vector<std::vector<double>> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // the header
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');)
      row.push_back(cell.empty() || cell == "nan" ? std::nan("") : std::stod(cell));
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace ilmr::sim
