// The replay page: the recorded episode as compact integer JSON (docs/replay.md) pasted into
// the player of src/report/assets/. Everything the player draws is derived from that data;
// after each frame the page's body carries data-time, data-drawn and data-errors so a headless
// browser can check the drawing (tests/experiment/replay_test.cpp).
#include "sacrwb/report/replay_page.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string_view>

#include "assets.h"
#include "sacrwb/core/error.h"
#include "sacrwb/sim/layout.h"

namespace sacrwb::report {
namespace {

// Quantisation of the embedded data: the page is a few hundred kB for 300 steps, and these
// steps are finer than anything visible at the canvas scale.
constexpr double kLengthStepsPerMetre = 100.0;   // cm
constexpr double kAngleStepsPerRadian = 1000.0;  // mrad
constexpr double kAccStepsPerMps2 = 100.0;       // cm/s^2
constexpr double kTimeStepsPerSecond = 100.0;    // cs
// Box paths are sampled every 0.1 m; one point in this many is enough to draw them.
constexpr std::size_t kPathPointStride = 10;

long long quantise(double value, double steps_per_unit) {
  return std::llround(value * steps_per_unit);
}

// Integers in a JSON array, comma-separated.
class JsonInts {
 public:
  explicit JsonInts(std::ostringstream& out) : out_(out) {}
  JsonInts& operator<<(long long v) {
    if (!first_) out_ << ',';
    first_ = false;
    out_ << v;
    return *this;
  }

 private:
  std::ostringstream& out_;
  bool first_ = true;
};

// A JSON string; '<' is escaped too, so the data can never close its <script> element.
std::string json_string(const std::string& s) {
  std::ostringstream out;
  out << '"';
  for (const unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out << '\\' << c;
    } else if (c < 0x20 || c == '<' || c == '>' || c == '&') {
      static const char* kHex = "0123456789abcdef";
      out << "\\u00" << kHex[c >> 4] << kHex[c & 15];
    } else {
      out << c;
    }
  }
  out << '"';
  return out.str();
}

void write_segment(std::ostringstream& out, sim::Vec2 a, sim::Vec2 b) {
  out << '[';
  JsonInts(out) << quantise(a.x, kLengthStepsPerMetre) << quantise(a.y, kLengthStepsPerMetre)
                << quantise(b.x, kLengthStepsPerMetre) << quantise(b.y, kLengthStepsPerMetre);
  out << ']';
}

// Lane centre lines (approach lanes from their upstream end to the stop line, exit lanes
// from the box to their end), stop lines, control zones and paths through the box.
void write_geometry(std::ostringstream& out, const sim::Layout& base,
                    const sim::RoadLengths& roads) {
  const sim::LayoutConfig& cfg = base.config();
  const sim::Layout layout = base.with_roads(roads);
  std::set<int> approach_links, exit_links;
  std::ostringstream approaches, exits, stops, zones, paths;
  for (sim::MovementId m = 0; m < sim::kNumMovements; ++m) {
    const sim::Route& r = layout.route(m);
    const sim::Vec2 stop = r.stop_line_point;
    if (approach_links.insert(r.approach_link).second) {
      const char* sep = approach_links.size() > 1 ? "," : "";
      approaches << sep;
      write_segment(approaches, stop - r.approach_dir * r.box_entry_m, stop);
      zones << sep;
      write_segment(zones, stop - r.approach_dir * cfg.control_distance_m, stop);
      const sim::Vec2 across{-r.approach_dir.y * 0.5 * cfg.lane_width_m,
                             r.approach_dir.x * 0.5 * cfg.lane_width_m};
      stops << sep;
      write_segment(stops, stop - across, stop + across);
    }
    if (exit_links.insert(r.exit_link).second) {
      if (exit_links.size() > 1) exits << ',';
      write_segment(exits, r.path.end(), r.path.end() + r.exit_dir * (r.end_m - r.exit_start_m));
    }
    if (m > 0) paths << ',';
    paths << '[';
    JsonInts path(paths);
    const auto& pts = r.path.points();
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (i % kPathPointStride == 0 || i + 1 == pts.size())
        path << quantise(pts[i].x, kLengthStepsPerMetre)
             << quantise(pts[i].y, kLengthStepsPerMetre);
    paths << ']';
  }
  out << "{\"lane_width\":" << quantise(cfg.lane_width_m, kLengthStepsPerMetre)
      << ",\"box_half\":" << quantise(layout.box_half_size_m(), kLengthStepsPerMetre)
      << ",\"control\":" << quantise(cfg.control_distance_m, kLengthStepsPerMetre)
      << ",\"approach_lanes\":[" << approaches.str() << "],\"exit_lanes\":[" << exits.str()
      << "],\"stop_lines\":[" << stops.str() << "],\"control_zones\":[" << zones.str()
      << "],\"paths\":[" << paths.str() << "]}";
}

// Pastes `value` over the first `key` of `page`.
std::string fill_template(std::string page, std::string_view key, std::string_view value) {
  const std::size_t at = page.find(key);
  if (at == std::string::npos) throw Error("replay page: the template has no " + std::string(key));
  return page.replace(at, key.size(), value);
}

// The player page without its data: the skeleton with its style sheet and script, each pasted
// over a placeholder line of its own.
const std::string& page_template() {
  static const std::string page = fill_template(
      fill_template(std::string(assets::replay_html()), "@STYLE@\n", assets::replay_css()),
      "@SCRIPT@\n", assets::replay_js());
  return page;
}

}  // namespace

std::string replay_json(const Replay& rep) {
  std::ostringstream out;
  out << "{\"format\":\"sacrwb-replay-1\",\"controller\":" << json_string(rep.controller)
      << ",\"demand\":" << json_string(rep.demand) << ",\"layout\":" << json_string(rep.layout)
      << ",\"seed\":" << rep.seed
      << ",\"decision_interval\":" << quantise(rep.decision_interval_s, kTimeStepsPerSecond)
      << ",\"geometry\":";
  const sim::Layout base(rep.layout_config);
  write_geometry(
      out, base,
      rep.nodes.empty() ? sim::RoadLengths::uniform(rep.layout_config) : rep.nodes.front().roads);
  if (!rep.nodes.empty()) {
    // Each intersection: row, col, centre (cm) and the index of its geometry, one geometry per
    // distinct set of road lengths.
    std::vector<const sim::RoadLengths*> distinct;
    std::ostringstream nodes, geometries;
    for (std::size_t k = 0; k < rep.nodes.size(); ++k) {
      const ReplayNode& n = rep.nodes[k];
      std::size_t g = 0;
      while (g < distinct.size() && (distinct[g]->approach_m != n.roads.approach_m ||
                                     distinct[g]->exit_m != n.roads.exit_m))
        ++g;
      if (g == distinct.size()) {
        if (g > 0) geometries << ',';
        write_geometry(geometries, base, n.roads);
        distinct.push_back(&n.roads);
      }
      if (k > 0) nodes << ',';
      nodes << '[';
      JsonInts(nodes) << n.row << n.col << quantise(n.x_m, kLengthStepsPerMetre)
                      << quantise(n.y_m, kLengthStepsPerMetre) << static_cast<long long>(g);
      nodes << ']';
    }
    out << ",\"geometries\":[" << geometries.str() << "],\"nodes\":[" << nodes.str() << ']';
  }

  // Sizes and movements once per vehicle, not once per frame.
  out << ",\"vehicles\":[";
  std::set<sim::VehicleId> seen;
  for (const ReplayFrame& f : rep.frames)
    for (const ReplayVehicle& v : f.vehicles) {
      if (!seen.insert(v.id).second) continue;
      if (seen.size() > 1) out << ',';
      out << '[';
      JsonInts(out) << v.id << v.movement << quantise(v.length_m, kLengthStepsPerMetre)
                    << quantise(v.width_m, kLengthStepsPerMetre);
      out << ']';
    }
  out << "],\"frames\":[";
  for (std::size_t i = 0; i < rep.frames.size(); ++i) {
    const ReplayFrame& f = rep.frames[i];
    if (i > 0) out << ',';
    out << '[';
    JsonInts(out) << quantise(f.time_s, kTimeStepsPerSecond)
                  << quantise(f.awt_s, kTimeStepsPerSecond) << f.queued_veh
                  << static_cast<long long>(f.crossed) << static_cast<long long>(f.collisions);
    out << ",[";
    JsonInts vehicles(out);
    for (const ReplayVehicle& v : f.vehicles)
      vehicles << v.id << quantise(v.x_m, kLengthStepsPerMetre)
               << quantise(v.y_m, kLengthStepsPerMetre)
               << quantise(v.heading_rad, kAngleStepsPerRadian)
               << quantise(v.acc_mps2, kAccStepsPerMps2) << (v.controlled ? 1 : 0);
    out << "]]";
  }
  out << "]}";
  return out.str();
}

std::string replay_html(const Replay& rep) {
  return fill_template(page_template(), "@DATA@", replay_json(rep));
}

std::size_t write_replay_page(const Replay& replay, const std::string& out_path) {
  const std::string page = replay_html(replay);
  std::ofstream out(out_path, std::ios::binary);
  if (out) out << page;
  if (!out) throw ConfigError("", "", "--out: cannot write " + out_path);
  return page.size();
}

}  // namespace sacrwb::report
