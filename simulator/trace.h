// The per-tick trace (CSV) of a simulated run: t,x,y,h,v,curvature of the
// robot, then whatever reference columns the caller names (e.g. ref_x, ref_y,
// deviation). Heading is written in degrees; numbers with a fixed number of
// decimals, so the same run gives the same file byte for byte.
#pragma once

#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "hal/hal.h"

namespace ilmr::sim {

// The fixed columns, in order.
inline constexpr const char* kTraceColumns[] = {"t", "x", "y", "h", "v", "curvature"};

class TraceWriter {
 public:
  // Writes the header line at once.
  TraceWriter(std::ostream& out, std::vector<std::string> extra_columns = {});
  // One row; `extra` gives the caller's columns (missing ones are left empty,
  // NaN is written empty too).
  void Row(double t, const hal::Pose& pose, double speed, double curvature,
           std::span<const double> extra = {});
  size_t Rows() const { return rows_; }

 private:
  std::ostream& out_;
  size_t extra_ = 0;
  size_t rows_ = 0;
};

// The rows of a trace file TraceWriter wrote, its header skipped: one double
// per column, an empty cell (or `nan`) as NaN. Empty when it cannot be read.
std::vector<std::vector<double>> ReadTraceRows(const std::string& path);

}  // namespace ilmr::sim
