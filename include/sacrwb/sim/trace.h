// `--trace FILE.csv`: every vehicle's state at every decision step (docs/architecture.md), the
// data behind the replay page and a way to analyse runs in other tools.
#pragma once

#include <string>

#include "sacrwb/core/csv.h"
#include "sacrwb/sim/backend.h"

namespace sacrwb::sim {

class TraceWriter {
 public:
  explicit TraceWriter(const std::string& path);
  // One row per live vehicle: time_s, id, movement, pos_m (route), d_m (from the stop line),
  // x_m, y_m, heading_rad, speed_mps, acc_mps2, controlled (in the zone and driven by the
  // controller).
  void write(const TrafficView& view);

 private:
  CsvWriter out_;
};

}  // namespace sacrwb::sim
