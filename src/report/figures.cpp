// Figures from result files (docs/results-files.md, table "Figures"): each figure is written as
// NAME.dat (the plotted numbers, one block per series) and NAME.gp (a gnuplot script reading
// only NAME.dat), then rendered by gnuplot to NAME.png and NAME.svg in the figures folder.
#include "sacrwb/report/figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "sacrwb/core/csv.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/subprocess.h"
#include "sacrwb/core/training_log.h"
#include "sacrwb/sim/metric_table.h"

namespace sacrwb::report {
namespace fs = std::filesystem;
namespace {

// About the paper's figure proportions; large enough to read in the HTML report.
constexpr int kFigureWidthPx = 800;
constexpr int kFigureHeightPx = 500;
// One panel of a figure of several (the delay-collision trade-off): a figure grows by panels,
// up to kMaxPanelColumns across, so each stays as legible as a single figure's half.
constexpr int kPanelWidthPx = 440;
constexpr int kPanelHeightPx = 380;
constexpr int kMaxPanelColumns = 3;
// Point shapes (gnuplot pt) told apart in black and white, assigned by scenario index.
const int kPointTypes[] = {7, 5, 9, 11, 13, 15};
constexpr std::size_t kPointTypeCount = sizeof(kPointTypes) / sizeof(kPointTypes[0]);
// Per-episode training values are noisy; the paper's curves are smoothed over about 10.
constexpr int kMovingAverageEpisodes = 10;
// Opacity of the 95% interval bands: light enough to see overlapping variants.
constexpr double kBandOpacity = 0.2;
// Series colours (colour-blind-safe Okabe-Ito order), assigned by series index.
const char* const kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                "#E69F00", "#56B4E9", "#F0E442", "#000000"};
constexpr std::size_t kColourCount = sizeof(kColours) / sizeof(kColours[0]);
// The faint raw curve under a moving average (a light tint of the first colour).
constexpr const char* kFaintColour = "#A6CBE3";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const char* colour(std::size_t i) { return kColours[i % kColourCount]; }

// ---------------------------------------------------------------------------------------------
// Reading inputs

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

// Whether a file holds data after its `header_lines`: a run or sweep that has only begun has
// a header and no rows yet, and makes no figure rather than a gnuplot error.
bool has_data(const fs::path& p, int header_lines) {
  std::ifstream in(p);
  std::string line;
  int lines = 0;
  while (lines <= header_lines && std::getline(in, line))
    if (line.find_first_not_of(" \t\r,") != std::string::npos && line[0] != '#') ++lines;
  return lines > header_lines;
}

// The CSV files DIR/*.csv with rows, sorted by name so that series order (and colours) are
// deterministic.
std::vector<fs::path> csv_files_in(const fs::path& dir) {
  const std::string suffix = ".csv";
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0 &&
        has_data(e.path(), 1))
      out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// A numeric column found by header name; empty fields ("not applicable") become NaN.
std::vector<double> numeric_column(const CsvTable& t, const std::string& name) {
  const int c = t.column(name);
  if (c < 0)
    throw InputError(t.path + ": no column '" + name + "' (expected by docs/results-files.md)");
  std::vector<double> out;
  out.reserve(t.rows.size());
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    out.push_back(t.rows[r][c].empty() ? kNaN : parse_csv_number(t, r, c));
  return out;
}

std::vector<std::string> text_column(const CsvTable& t, const std::string& name) {
  const int c = t.column(name);
  if (c < 0)
    throw InputError(t.path + ": no column '" + name + "' (expected by docs/results-files.md)");
  std::vector<std::string> out;
  for (const auto& row : t.rows) out.push_back(row[c]);
  return out;
}

// A headerless N x M matrix of numbers (the attention files).
std::vector<std::vector<double>> read_matrix(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open file");
  std::vector<std::vector<double>> rows;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::vector<double> row;
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      while (*end == ' ' || *end == '\t' || *end == '\r') ++end;
      // -inf is a masked key in the attention files; nan is no number at all.
      if (end == cell.c_str() || *end != '\0' || std::isnan(v))
        throw InputError(path.string() + ":" + std::to_string(lineno) +
                         ": expected a number, got '" + cell + "'");
      row.push_back(v);
    }
    if (!rows.empty() && row.size() != rows.front().size())
      throw InputError(path.string() + ":" + std::to_string(lineno) + ": expected " +
                       std::to_string(rows.front().size()) + " columns, got " +
                       std::to_string(row.size()));
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw InputError(path.string() + ": empty matrix");
  return rows;
}

// The `variant = "..."` key of a run's config.toml, for legends; "" when absent.
std::string run_variant(const fs::path& dir) {
  std::ifstream in(dir / "config.toml");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("[", 0) == 0) break;  // top-level keys come before the first table
    if (line.rfind("variant", 0) != 0) continue;
    const auto q1 = line.find('"');
    const auto q2 = q1 == std::string::npos ? q1 : line.find('"', q1 + 1);
    if (q2 != std::string::npos) return line.substr(q1 + 1, q2 - q1 - 1);
  }
  return "";
}

std::string run_label(const fs::path& dir) {
  const std::string v = run_variant(dir);
  return v.empty() ? std::string("SAC-RWB") : "SAC-RWB " + v;
}

// ---------------------------------------------------------------------------------------------
// Writing the data and the script

std::string number(double v) {
  if (!std::isfinite(v)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// A gnuplot single-quoted string: no escapes inside, a quote is doubled; a control character
// (a newline in a file name) would end the command, so it becomes a space.
std::string gp_string(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "''";
    else
      out += static_cast<unsigned char>(c) < 0x20 ? ' ' : c;
  }
  return out + "'";
}

struct Figure {
  std::string title;
  std::string setup;  // gnuplot settings after the common ones (labels, ranges, key)
  std::string plot;   // the plot command, reading the variable `data`
  std::string data;   // NAME.dat
  int width_px = kFigureWidthPx, height_px = kFigureHeightPx;
  // A multiplot cannot be `replot`ted: the SVG then runs `plot` again.
  bool multiplot = false;
};

// One data block per series, separated by two blank lines (gnuplot's `index`).
class DataWriter {
 public:
  void block(const std::string& comment, const std::vector<std::vector<double>>& columns) {
    if (blocks_++) out_ << "\n\n";
    out_ << "# " << comment << "\n";
    const std::size_t n = columns.empty() ? 0 : columns.front().size();
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < columns.size(); ++c)
        out_ << (c ? " " : "") << number(columns[c][i]);
      out_ << "\n";
    }
  }
  std::string str() const { return out_.str(); }

 private:
  std::ostringstream out_;
  int blocks_ = 0;
};

std::string axis_labels(const std::string& x, const std::string& y) {
  return "set xlabel " + gp_string(x) + "\nset ylabel " + gp_string(y) + "\n";
}

std::string script(const std::string& name, const fs::path& root,
                   const std::vector<fs::path>& inputs, const Figure& f) {
  std::ostringstream s;
  s << "# " << name << ": " << f.title << "\n"
    << "# Made by sacrwb from";
  for (const auto& p : inputs) s << " " << p.lexically_relative(root).string();
  s << " (see docs/results-files.md); edit and rerun with `gnuplot " << name << ".gp`.\n"
    << "data = " << gp_string(name + ".dat") << "\n"
    << "set terminal pngcairo size " << f.width_px << "," << f.height_px
    << " noenhanced font 'sans,10' background '#ffffff'\n"
    << "set output " << gp_string(name + ".png") << "\n"
    << (f.multiplot ? "" : "set title " + gp_string(f.title) + "\n")
    << "set grid lc rgb '#dddddd'\n"
    << "set border lc rgb '#444444'\n"
    << "set datafile missing 'NaN'\n"
    << "set key opaque box lc rgb '#cccccc' samplen 3\n"  // a legend never hides behind data
    << f.setup << f.plot << "\n"
    << "set terminal svg size " << f.width_px << "," << f.height_px
    << " noenhanced font 'sans,10' background '#ffffff'\n"
    << "set output " << gp_string(name + ".svg") << "\n"
    << (f.multiplot ? f.plot + "\n" : std::string("replot\n")) << "unset output\n";
  return s.str();
}

// A mean line with its shaded 95% interval; block columns: x, mean, low, high.
std::string band_and_line(std::size_t block, std::size_t colour_index, const std::string& title) {
  const std::string c = gp_string(colour(colour_index));
  char opacity[16];
  std::snprintf(opacity, sizeof opacity, "%.2f", kBandOpacity);
  return "data index " + std::to_string(block) + " using 1:3:4 with filledcurves fc rgb " + c +
         " fs transparent solid " + opacity + " noborder notitle, data index " +
         std::to_string(block) + " using 1:2 with lines lc rgb " + c + " lw 2 title " +
         gp_string(title);
}

// Mean and 95% half-width columns of a curves/VARIANT.csv as x, mean, low, high (a missing
// half-width, e.g. from a single seed, draws no band).
std::vector<std::vector<double>> mean_band(const CsvTable& t, const std::string& key) {
  const auto x = numeric_column(t, "episode");
  const auto m = numeric_column(t, key);
  const auto h = numeric_column(t, key + "_ci95");
  std::vector<double> lo(m.size()), hi(m.size());
  for (std::size_t i = 0; i < m.size(); ++i) {
    const double w = std::isfinite(h[i]) ? h[i] : 0.0;
    lo[i] = m[i] - w;
    hi[i] = m[i] + w;
  }
  return {x, m, lo, hi};
}

// Trailing mean over the last kMovingAverageEpisodes finite values.
std::vector<double> moving_average(const std::vector<double>& v) {
  std::vector<double> out(v.size(), kNaN);
  for (std::size_t i = 0; i < v.size(); ++i) {
    double sum = 0.0;
    int n = 0;
    const std::size_t first = i + 1 >= kMovingAverageEpisodes ? i + 1 - kMovingAverageEpisodes : 0;
    for (std::size_t j = first; j <= i; ++j)
      if (std::isfinite(v[j])) sum += v[j], ++n;
    if (n) out[i] = sum / n;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// The figures. Each has an `inputs` function (the files it reads; empty when it cannot be
// made) and a `build` function.

using InputsFn = std::function<std::vector<fs::path>(const fs::path& dir)>;
using BuildFn = std::function<Figure(const fs::path& dir, const std::vector<fs::path>& inputs)>;

struct FigureSpec {
  std::string name;
  InputsFn inputs;
  BuildFn build;
};

// The paths that hold data after `header_lines` (1 for the CSVs, 0 for the matrices).
std::vector<fs::path> with_data(std::vector<fs::path> paths, int header_lines = 1) {
  std::vector<fs::path> out;
  for (auto& p : paths)
    if (has_data(p, header_lines)) out.push_back(std::move(p));
  return out;
}

// Training curves: a run's metrics.csv (raw and moving average), else an ablation's
// curves/full.csv (mean over seeds with its band).
std::vector<fs::path> training_inputs(const fs::path& dir) {
  if (has_data(dir / "metrics.csv", 1)) return {dir / "metrics.csv"};
  return with_data({dir / "curves" / "full.csv"});
}

Figure training_figure(const fs::path& dir, const std::vector<fs::path>& inputs,
                       const std::string& key, const std::string& title, const std::string& ylabel,
                       const std::string& key_position) {
  Figure f;
  f.title = title;
  f.setup = axis_labels("episode", ylabel) + "set key " + key_position + "\n";
  DataWriter d;
  if (inputs.front().filename() == "metrics.csv") {
    const TrainingLog log = read_training_log(inputs.front().string());
    for (const std::string& c : {key, std::string("episode")})
      if (!log.has(c))
        throw InputError(log.path + ": no column '" + c + "' (expected by docs/results-files.md)");
    std::vector<double> episode, v;
    for (const EpisodeRecord& e : log.episodes) {
      episode.push_back(static_cast<double>(e.episode));
      v.push_back(e.value(key).value_or(kNaN));
    }
    d.block(key + " per episode: episode, raw, moving average", {episode, v, moving_average(v)});
    const std::string who = run_label(dir);
    f.plot = "plot data index 0 using 1:2 with lines lc rgb " + gp_string(kFaintColour) +
             " lw 1 title " + gp_string(who + ", per episode") +
             ", data index 0 using 1:3 with lines lc rgb " + gp_string(colour(0)) + " lw 2 title " +
             gp_string(who + ", " + std::to_string(kMovingAverageEpisodes) + "-episode mean");
  } else {
    const CsvTable t = read_csv(inputs.front().string());
    d.block("full: episode, mean, mean - ci95, mean + ci95", mean_band(t, key));
    f.plot = "plot " + band_and_line(0, 0, "full (mean over seeds, 95% interval)");
  }
  f.data = d.str();
  return f;
}

// One series per curves/VARIANT.csv, named by `label`.
Figure ablation_curves(const std::vector<fs::path>& inputs, const std::string& key,
                       const std::string& title, const std::string& ylabel,
                       const std::string& key_position,
                       const std::function<std::string(const std::string&)>& label) {
  Figure f;
  f.title = title;
  f.setup = axis_labels("episode", ylabel) + "set key " + key_position + "\n";
  DataWriter d;
  std::vector<std::string> parts;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const std::string variant = inputs[i].stem().string();
    d.block(variant + ": episode, mean, mean - ci95, mean + ci95",
            mean_band(read_csv(inputs[i].string()), key));
    parts.push_back(band_and_line(i, i, label(variant)));
  }
  f.plot = "plot ";
  for (std::size_t i = 0; i < parts.size(); ++i) f.plot += (i ? ", \\\n     " : "") + parts[i];
  f.data = d.str();
  return f;
}

// Ramp figures: one line per ramp/CONTROLLER.csv, and the demand on the right axis.
Figure ramp_figure(const std::vector<fs::path>& inputs, const std::string& key,
                   const std::string& title, const std::string& ylabel) {
  Figure f;
  f.title = title;
  f.setup = axis_labels("time (s)", ylabel) +
            "set y2label 'demand (veh/h)'\nset y2tics\nset ytics nomirror\nset key top left\n";
  DataWriter d;
  f.plot = "plot ";
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const CsvTable t = read_csv(inputs[i].string());
    const std::string controller = inputs[i].stem().string();
    d.block(controller + ": t_s, demand_vph, " + key,
            {numeric_column(t, "t_s"), numeric_column(t, "demand_vph"), numeric_column(t, key)});
    f.plot += (i ? ", \\\n     " : "") + std::string("data index ") + std::to_string(i) +
              " using 1:3 with lines lc rgb " + gp_string(colour(i)) + " lw 2 title " +
              gp_string(controller);
  }
  // Every controller sees the same ramp; draw the demand of the first.
  f.plot +=
      ", \\\n     data index 0 using 1:2 axes x1y2 with lines dt 2 lc rgb '#777777' "
      "lw 1 title 'demand (right axis)'";
  f.data = d.str();
  return f;
}

// Ablation metrics against demand, one line with error bars per variant in table.csv.
Figure versus_demand(const std::vector<fs::path>& inputs, const std::string& title,
                     const std::string& ylabel,
                     const std::function<double(const CsvTable&, std::size_t, bool)>& bound,
                     const std::string& key) {
  const CsvTable t = read_csv(inputs.front().string());
  const auto variants = text_column(t, "variant");
  const auto demand = numeric_column(t, "demand_vph");
  const auto value = numeric_column(t, key);
  std::vector<std::string> order;  // variants in table order
  for (const auto& v : variants)
    if (std::find(order.begin(), order.end(), v) == order.end()) order.push_back(v);
  Figure f;
  f.title = title;
  f.setup = axis_labels("demand (veh/h)", ylabel) +
            "set key top left\nset offsets graph 0.03, graph 0.03, 0, 0\n";
  DataWriter d;
  f.plot = "plot ";
  for (std::size_t k = 0; k < order.size(); ++k) {
    std::vector<std::size_t> rows;
    for (std::size_t r = 0; r < variants.size(); ++r)
      if (variants[r] == order[k]) rows.push_back(r);
    std::sort(rows.begin(), rows.end(),
              [&](std::size_t a, std::size_t b) { return demand[a] < demand[b]; });
    std::vector<double> x, y, lo, hi;
    for (std::size_t r : rows) {
      x.push_back(demand[r]);
      y.push_back(value[r]);
      lo.push_back(bound(t, r, false));
      hi.push_back(bound(t, r, true));
    }
    d.block(order[k] + ": demand_vph, " + key + ", low, high", {x, y, lo, hi});
    f.plot += (k ? ", \\\n     " : "") + std::string("data index ") + std::to_string(k) +
              " using 1:2:3:4 with yerrorlines lc rgb " + gp_string(colour(k)) +
              " lw 2 pt 7 ps 0.8 title " + gp_string(order[k]);
  }
  f.data = d.str();
  return f;
}

// The headline trade-off of a compare table: delay (vehicles still waiting included) against
// the collision rate, one panel per (demand, rv_rate), one colour per controller and one point
// shape per (layout, IDM preset); bars: the Wilson 95% interval of the collision rate and the
// Student-t 95% half-width of the delay. A controller that is fast because it collides, or
// safe because it lets vehicles wait, shows at once.
Figure delay_vs_collisions(const std::vector<fs::path>& inputs) {
  const CsvTable t = read_csv(inputs.front().string());
  const auto layout = text_column(t, "layout"), idm = text_column(t, "idm");
  const auto rv = text_column(t, "rv_rate"), demand = text_column(t, "demand");
  const auto controller = text_column(t, "controller");
  // Tables written before compare.networks have no network column: one intersection.
  const auto network = t.column("network") >= 0 ? text_column(t, "network")
                                                : std::vector<std::string>(t.rows.size(), "1x1");
  const auto demand_vph = numeric_column(t, "demand_vph");
  const auto cr = numeric_column(t, "cr_pct"), cr_lo = numeric_column(t, "cr_lo_pct"),
             cr_hi = numeric_column(t, "cr_hi_pct");
  const auto delay = numeric_column(t, "delay_s"),
             delay_ci = numeric_column(t, sim::interval_column("delay_s"));
  // Panels, controllers and scenarios in table order.
  auto first_seen = [](std::vector<std::string>& order, const std::string& v) {
    const auto it = std::find(order.begin(), order.end(), v);
    if (it != order.end()) return static_cast<std::size_t>(it - order.begin());
    order.push_back(v);
    return order.size() - 1;
  };
  // Grids of several sizes share a panel: their arrival rates differ, so the title has none.
  const bool several_networks = std::any_of(
      network.begin(), network.end(), [&](const std::string& n) { return n != network.front(); });
  std::vector<std::string> panels, controllers, scenarios;
  std::vector<std::size_t> panel_of, controller_of, scenario_of;
  std::vector<std::string> panel_title;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const std::size_t p = first_seen(panels, demand[r] + "\n" + rv[r]);
    if (p == panel_title.size())
      panel_title.push_back(
          demand[r] + " demand" +
          (several_networks ? "" : " (" + number(std::round(demand_vph[r])) + " veh/h)") +
          (rv[r] == "1" ? "" : ", rv_rate " + rv[r]));
    panel_of.push_back(p);
    controller_of.push_back(first_seen(controllers, controller[r]));
    scenario_of.push_back(first_seen(
        scenarios, layout[r] + " layout, " + idm[r] + " IDM" +
                       (network[r] == "1x1" ? std::string() : ", " + network[r] + " network")));
  }
  const int columns = static_cast<int>(std::min<std::size_t>(panels.size(), kMaxPanelColumns));
  const int rows = static_cast<int>((panels.size() + columns - 1) / columns);
  Figure f;
  f.title = "Delay (waiting vehicles included) against collision rate";
  f.multiplot = true;
  f.width_px = std::max(kFigureWidthPx, columns * kPanelWidthPx);
  f.height_px = std::max(kFigureHeightPx, rows * kPanelHeightPx);
  // Both quantities are >= 0; the headroom above the points keeps the key off them.
  f.setup = axis_labels(sim::axis_label("collision_rate_pct"), sim::axis_label("delay_s")) +
            "set key top right font ',8'\nset xrange [0:*]\nset yrange [0:*]\n"
            "set offsets 0, graph 0.08, graph 0.3, 0\n";
  DataWriter d;
  std::size_t block = 0;
  std::vector<bool> titled(controllers.size(), false);
  f.plot = "set multiplot layout " + std::to_string(rows) + "," + std::to_string(columns) +
           " title " + gp_string(f.title) + "\n";
  for (std::size_t p = 0; p < panels.size(); ++p) {
    std::vector<std::string> parts;
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      if (panel_of[r] != p) continue;
      const double w = std::isfinite(delay_ci[r]) ? delay_ci[r] : 0.0;
      d.block(panel_title[p] + ", " + controller[r] + ", " + scenarios[scenario_of[r]] +
                  ": cr_pct, delay_s, cr_lo_pct, cr_hi_pct, delay low, delay high",
              {{cr[r]}, {delay[r]}, {cr_lo[r]}, {cr_hi[r]}, {delay[r] - w}, {delay[r] + w}});
      // The first panel's key names the controllers (colour) and, with several, the scenarios
      // (shape); a controller missing from it gets a key entry there.
      const bool named = p == 0 && !titled[controller_of[r]];
      if (named) titled[controller_of[r]] = true;
      parts.push_back(
          "data index " + std::to_string(block++) + " using 1:2:3:4:5:6 with xyerrorbars lc rgb " +
          gp_string(colour(controller_of[r])) + " pt " +
          std::to_string(kPointTypes[scenario_of[r] % kPointTypeCount]) + " ps 1.2 lw 1.5 " +
          (named ? "title " + gp_string(controller[r]) : "notitle"));
    }
    if (p == 0)
      for (std::size_t c = 0; c < controllers.size(); ++c)
        if (!titled[c])
          parts.push_back("keyentry with points lc rgb " + gp_string(colour(c)) + " pt " +
                          std::to_string(kPointTypes[0]) + " title " + gp_string(controllers[c]));
    if (p == 0 && scenarios.size() > 1)
      for (std::size_t k = 0; k < scenarios.size(); ++k)
        parts.push_back("keyentry with points lc rgb '#444444' pt " +
                        std::to_string(kPointTypes[k % kPointTypeCount]) + " title " +
                        gp_string(scenarios[k]));
    f.plot += (p == 0 ? "" : "unset key\n") + std::string("set title ") +
              gp_string(panel_title[p]) + "\nplot ";
    for (std::size_t i = 0; i < parts.size(); ++i) f.plot += (i ? ", \\\n     " : "") + parts[i];
    f.plot += "\n";
  }
  f.plot += "unset multiplot\nset key top right font ',8'";
  f.data = d.str();
  return f;
}

// A bound from the metric's Student-t half-width column (sim::interval_column; empty: no bar).
std::function<double(const CsvTable&, std::size_t, bool)> ci95_bound(const std::string& key) {
  return [key, ci = sim::interval_column(key)](const CsvTable& t, std::size_t r, bool upper) {
    const double m = numeric_column(t, key)[r];
    const double h = numeric_column(t, ci)[r];
    const double w = std::isfinite(h) ? h : 0.0;
    return upper ? m + w : m - w;
  };
}

// Attention: a run's analysis/ or an ablation's analysis/full/.
fs::path attention_file(const fs::path& dir, const std::string& which) {
  const std::string name = "attention_l0_h0_" + which + ".csv";
  if (is_file(dir / "analysis" / "full" / name)) return dir / "analysis" / "full" / name;
  return dir / "analysis" / name;
}

Figure attention_figure(const fs::path& dir, const std::vector<fs::path>& inputs,
                        const std::string& title) {
  const auto m = read_matrix(inputs.front());
  const bool run = inputs.front().parent_path().filename() == "analysis";
  const std::string who = run ? run_label(dir) : std::string("full");
  Figure f;
  f.title = title + ", layer 0, head 0 (" + who + ")";
  const std::string rows = std::to_string(m.size()), cols = std::to_string(m.front().size());
  f.setup = axis_labels("key step (decision steps, 0 = oldest)",
                        "query step (decision steps, 0 = oldest)") +
            "set cblabel 'score (-)'\nset size ratio -1\nunset key\nset grid front\n"
            "set xrange [-0.5:" +
            cols + "-0.5]\nset yrange [" + rows +
            "-0.5:-0.5]\n"
            "set palette defined (0 '#440154', 1 '#3B528B', 2 '#21918C', 3 '#5EC962', "
            "4 '#FDE725')\n";
  std::ostringstream d;
  d << "# " << inputs.front().filename().string() << ": row = query step, column = key step\n";
  for (const auto& row : m) {
    for (std::size_t c = 0; c < row.size(); ++c) d << (c ? " " : "") << number(row[c]);
    d << "\n";
  }
  f.data = d.str();
  f.plot = "plot data matrix with image";
  return f;
}

// Sensitivity: one curve per analysis/VARIANT/sensitivity.csv, else the run's own.
std::vector<fs::path> sensitivity_inputs(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (fs::is_directory(dir / "analysis", ec))
    for (const auto& e : fs::directory_iterator(dir / "analysis", ec))
      if (e.is_directory() && has_data(e.path() / "sensitivity.csv", 1))
        out.push_back(e.path() / "sensitivity.csv");
  std::sort(out.begin(), out.end());
  if (out.empty()) return with_data({dir / "analysis" / "sensitivity.csv"});
  return out;
}

Figure sensitivity_figure(const fs::path& dir, const std::vector<fs::path>& inputs) {
  Figure f;
  f.title = "Action sensitivity of the predicted risk";
  // Below the plot: the curves may rise or fall anywhere in the sweep.
  f.setup =
      axis_labels("last acceleration (m/s^2)", "P(collision)") + "set key below\nset bmargin 5\n";
  DataWriter d;
  f.plot = "plot ";
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const CsvTable t = read_csv(inputs[i].string());
    const bool run = inputs[i].parent_path().filename() == "analysis";
    const std::string who = run ? run_label(dir) : inputs[i].parent_path().filename().string();
    d.block(who + ": acc_mps2, risk", {numeric_column(t, "acc_mps2"), numeric_column(t, "risk")});
    f.plot += (i ? ", \\\n     " : "") + std::string("data index ") + std::to_string(i) +
              " using 1:2 with linespoints lc rgb " + gp_string(colour(i)) +
              " lw 2 pt 7 ps 0.6 title " + gp_string(who);
  }
  f.data = d.str();
  return f;
}

// risk-eval files (analyze risk-eval): one per analysis/VARIANT/, else the run's own.
std::vector<fs::path> risk_eval_inputs(const fs::path& dir, const std::string& file) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (fs::is_directory(dir / "analysis", ec))
    for (const auto& e : fs::directory_iterator(dir / "analysis", ec))
      if (e.is_directory() && has_data(e.path() / file, 1)) out.push_back(e.path() / file);
  std::sort(out.begin(), out.end());
  if (out.empty()) return with_data({dir / "analysis" / file});
  return out;
}

std::string risk_eval_label(const fs::path& dir, const fs::path& input) {
  return input.parent_path().filename() == "analysis" ? run_label(dir)
                                                      : input.parent_path().filename().string();
}

// Reliability over the decisive situations: mean P against the collision share, per bin.
Figure risk_reliability_figure(const fs::path& dir, const std::vector<fs::path>& inputs) {
  Figure f;
  f.title = "Reliability of the predicted risk on decisive situations";
  f.setup = axis_labels("mean predicted P(collision) in the bin", "collision share in the bin") +
            "set key top left\nset xrange [0:1]\nset yrange [0:1]\n";
  DataWriter d;
  f.plot = "plot x with lines dt 2 lc rgb " + gp_string(kFaintColour) + " title 'calibrated'";
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const CsvTable t = read_csv(inputs[i].string());
    std::vector<double> p, share;
    const std::vector<double> count = numeric_column(t, "count"), mp = numeric_column(t, "mean_p"),
                              cs = numeric_column(t, "collision_share");
    for (std::size_t r = 0; r < count.size(); ++r)
      if (count[r] > 0) {
        p.push_back(mp[r]);
        share.push_back(cs[r]);
      }
    const std::string who = risk_eval_label(dir, inputs[i]);
    d.block(who + ": mean_p, collision_share (non-empty bins)", {p, share});
    f.plot += ", \\\n     data index " + std::to_string(i) + " using 1:2 with linespoints lc rgb " +
              gp_string(colour(i)) + " lw 2 pt 7 ps 0.8 title " + gp_string(who);
  }
  f.data = d.str();
  return f;
}

// The sensitivity over the decisive situations: mean P and its 10-90 % band per last action.
Figure risk_sensitivity_figure(const fs::path& dir, const std::vector<fs::path>& inputs) {
  Figure f;
  f.title = "Predicted risk as the last action sweeps, decisive situations (mean, 10-90 %)";
  f.setup = axis_labels("last acceleration (m/s^2)", "P(collision)") +
            "set key below\nset bmargin 5\nset yrange [0:1]\n";
  DataWriter d;
  f.plot = "plot ";
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const CsvTable t = read_csv(inputs[i].string());
    const std::string who = risk_eval_label(dir, inputs[i]);
    d.block(who + ": acc_mps2, mean, p10, p90",
            {numeric_column(t, "acc_mps2"), numeric_column(t, "mean_risk"),
             numeric_column(t, "p10_risk"), numeric_column(t, "p90_risk")});
    f.plot += (i ? ", \\\n     " : "") + band_and_line(i, i, who);
  }
  f.data = d.str();
  return f;
}

std::string attention_variant_label(const std::string& v) {
  if (v == "full") return "full (biased attention)";
  if (v == "no-bias") return "no-bias (standard attention)";
  return v;
}

// The figure table of docs/results-files.md, in its order.
const std::vector<FigureSpec>& figure_specs() {
  static const std::vector<FigureSpec> specs = [] {
    std::vector<FigureSpec> s;
    s.push_back({"training_conflict", training_inputs, [](const fs::path& d, const auto& in) {
                   return training_figure(d, in, "conflict_rate", "Training conflict rate",
                                          "conflict rate (fraction of vehicle outcomes)",
                                          "top right");
                 }});
    s.push_back({"training_reward", training_inputs, [](const fs::path& d, const auto& in) {
                   return training_figure(d, in, "reward_total", "Training reward",
                                          "reward per transition (-)", "bottom right");
                 }});
    s.push_back({"ablation_reward_eff",
                 [](const fs::path& d) { return csv_files_in(d / "curves"); },
                 [](const fs::path&, const auto& in) {
                   return ablation_curves(in, "reward_eff", "Efficiency reward of the ablations",
                                          "efficiency reward per transition (-)", "bottom right",
                                          [](const std::string& v) { return v; });
                 }});
    // A compare table.csv written since delay_s counts waiting vehicles (it has
    // delay_crossed_s; an older table's delay_s meant what that column means now).
    s.push_back({"delay_vs_collisions",
                 [](const fs::path& d) -> std::vector<fs::path> {
                   if (!is_file(d / "table.csv")) return {};
                   const CsvTable t = read_csv((d / "table.csv").string());
                   if (t.column("controller") < 0 || t.column("delay_crossed_s") < 0 ||
                       t.rows.empty())
                     return {};
                   return {d / "table.csv"};
                 },
                 [](const fs::path&, const auto& in) { return delay_vs_collisions(in); }});
    s.push_back({"ramp_awt", [](const fs::path& d) { return csv_files_in(d / "ramp"); },
                 [](const fs::path&, const auto& in) {
                   return ramp_figure(in, "awt_s", "Average waiting time under rising demand",
                                      "running mean of " + sim::axis_label("awt_s"));
                 }});
    s.push_back({"ramp_aql", [](const fs::path& d) { return csv_files_in(d / "ramp"); },
                 [](const fs::path&, const auto& in) {
                   return ramp_figure(in, "aql_veh", "Average queue length under rising demand",
                                      "running mean of " + sim::axis_label("aql_veh"));
                 }});
    // Only an ablation's table.csv (it has a `variant` column) is plotted against demand.
    const InputsFn ablation_table = [](const fs::path& d) -> std::vector<fs::path> {
      if (!is_file(d / "table.csv")) return {};
      const CsvTable t = read_csv((d / "table.csv").string());
      if (t.column("variant") < 0 || t.rows.empty()) return {};
      return {d / "table.csv"};
    };
    s.push_back({"ablation_vs_demand_awt", ablation_table, [](const fs::path&, const auto& in) {
                   return versus_demand(in, "Average waiting time of the ablations vs demand",
                                        sim::axis_label("awt_s"), ci95_bound("awt_s"), "awt_s");
                 }});
    s.push_back({"ablation_vs_demand_aql", ablation_table, [](const fs::path&, const auto& in) {
                   return versus_demand(in, "Average queue length of the ablations vs demand",
                                        sim::axis_label("aql_veh"), ci95_bound("aql_veh"),
                                        "aql_veh");
                 }});
    s.push_back({"ablation_vs_demand_cr", ablation_table, [](const fs::path&, const auto& in) {
                   return versus_demand(
                       in, "Collision rate of the ablations vs demand (Wilson 95% interval)",
                       sim::axis_label("collision_rate_pct"),
                       [](const CsvTable& t, std::size_t r, bool upper) {
                         return numeric_column(t, upper ? "cr_hi_pct" : "cr_lo_pct")[r];
                       },
                       "cr_pct");
                 }});
    s.push_back({"risk_loss",
                 [](const fs::path& d) {
                   return with_data({d / "curves" / "full.csv", d / "curves" / "no-bias.csv"});
                 },
                 [](const fs::path&, const auto& in) {
                   return ablation_curves(
                       in, "risk_loss", "Risk-model loss, biased vs standard attention",
                       "risk-model loss (-)", "top right", attention_variant_label);
                 }});
    const auto attention = [&s](const std::string& which, const std::string& title) {
      s.push_back(
          {"attention_" + which,
           [which](const fs::path& d) { return with_data({attention_file(d, which)}, 0); },
           [title](const fs::path& d, const auto& in) { return attention_figure(d, in, title); }});
    };
    attention("raw", "Raw attention scores QK^T/sqrt(d)");
    attention("biased", "Biased attention scores QK^T/sqrt(d) + B");
    attention("bias", "Attention bias B");
    s.push_back({"sensitivity", sensitivity_inputs, sensitivity_figure});
    s.push_back({"risk_reliability",
                 [](const fs::path& d) { return risk_eval_inputs(d, "risk_eval_reliability.csv"); },
                 risk_reliability_figure});
    s.push_back({"risk_sensitivity",
                 [](const fs::path& d) { return risk_eval_inputs(d, "risk_eval_sensitivity.csv"); },
                 risk_sensitivity_figure});
    return s;
  }();
  return specs;
}

// ---------------------------------------------------------------------------------------------
// Running gnuplot

std::string gnuplot_path() {
  const std::string p = subprocess::find_on_path("gnuplot");
  if (p.empty())
    throw Error(
        "gnuplot not found on PATH; the figures need it (Debian: apt-get install gnuplot-nox)");
  return p;
}

// Runs gnuplot ARGS in CWD (when not empty) with no input; its stdout and stderr together.
subprocess::Output run_gnuplot(const std::string& gnuplot, const std::vector<std::string>& args,
                               const std::string& cwd) {
  subprocess::Command c;
  c.program = gnuplot;
  c.args = args;
  c.cwd = cwd;
  c.in = subprocess::Redirect::null();
  return subprocess::run_capture(c);
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(path.string() + ": cannot open for writing");
  out << text;
  if (!out) throw Error(path.string() + ": write failed");
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

std::vector<std::string> available_figures(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& spec : figure_specs())
    if (!spec.inputs(dir).empty()) out.push_back(spec.name);
  return out;
}

std::vector<std::string> figure_inputs(const std::string& dir, const std::string& name) {
  for (const auto& spec : figure_specs())
    if (spec.name == name) {
      std::vector<std::string> out;
      for (const auto& p : spec.inputs(dir)) out.push_back(p.string());
      return out;
    }
  throw Error("no figure named '" + name + "' (see docs/results-files.md)");
}

std::vector<FigureText> figure_texts(const std::string& dir) {
  const fs::path root(dir);
  std::error_code ec;
  if (!fs::is_directory(root, ec)) throw InputError(dir + ": not a directory");
  std::vector<FigureText> out;
  for (const auto& spec : figure_specs()) {
    const auto inputs = spec.inputs(root);
    if (inputs.empty()) continue;
    const Figure f = spec.build(root, inputs);
    out.push_back({spec.name, f.data, script(spec.name, root, inputs, f)});
  }
  return out;
}

std::vector<std::string> make_figures(const std::string& dir, const std::string& figures_dir) {
  const fs::path root(dir);
  const std::vector<FigureText> figures = figure_texts(dir);
  if (figures.empty()) return {};
  const std::string gnuplot = gnuplot_path();
  const fs::path out_dir = figures_dir.empty() ? root / "figures" : fs::path(figures_dir);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw Error(out_dir.string() + ": cannot create the figures folder: " + ec.message());
  std::vector<std::string> made;
  for (const auto& f : figures) {
    const std::string& name = f.name;
    write_text(out_dir / (name + ".dat"), f.data);
    write_text(out_dir / (name + ".gp"), f.script);
    const subprocess::Output r = run_gnuplot(gnuplot, {name + ".gp"}, out_dir.string());
    if (r.exit_code != 0)
      throw Error("gnuplot failed on " + (out_dir / (name + ".gp")).string() + " (exit " +
                  std::to_string(r.exit_code) + "): " + trimmed(r.text));
    for (const char* ext : {".png", ".svg"})
      if (fs::file_size(out_dir / (name + ext), ec) == 0 || ec)
        throw Error("gnuplot wrote no " + (out_dir / (name + ext)).string() + ": " +
                    trimmed(r.text));
    made.push_back(name);
  }
  return made;
}

std::string gnuplot_version() {
  const subprocess::Output r = run_gnuplot(gnuplot_path(), {"--version"}, "");
  if (r.exit_code != 0) throw Error("gnuplot --version failed: " + trimmed(r.text));
  return trimmed(r.text);
}

}  // namespace sacrwb::report
