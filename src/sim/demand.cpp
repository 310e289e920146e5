#include "sacrwb/sim/demand.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sacrwb/core/csv.h"
#include "sacrwb/core/error.h"
#include "sacrwb/core/units.h"

namespace sacrwb::sim {
namespace {

std::array<double, kNumMovements> uniform_flows(double controlled, double right) {
  std::array<double, kNumMovements> f{};
  for (int m = 0; m < kNumMovements; ++m) f[m] = m < kNumControlledMovements ? controlled : right;
  return f;
}

}  // namespace

DemandProfile DemandProfile::constant(double controlled_vph, double right_vph) {
  DemandProfile p;
  p.name_ = "constant";
  p.times_ = {0.0};
  p.flows_ = {uniform_flows(controlled_vph, right_vph)};
  p.max_vph_ = p.flows_[0];
  return p;
}

DemandProfile DemandProfile::per_movement(const std::array<double, kNumMovements>& vph) {
  DemandProfile p;
  p.name_ = "per-movement";
  p.times_ = {0.0};
  p.flows_ = {vph};
  p.max_vph_ = vph;
  return p;
}

DemandProfile DemandProfile::from_config(const DemandConfig& cfg) {
  const std::string& name = cfg.profile;
  const double k = cfg.scale;
  const double right = cfg.right_turn_vph * k;
  DemandProfile p;
  if (name == "low" || name == "medium" || name == "high" || name == "none") {
    const double f = name == "low"      ? kLowFlow_vph
                     : name == "medium" ? kMediumFlow_vph
                     : name == "high"   ? kHighFlow_vph
                                        : 0.0;
    p = constant(f * k, name == "none" ? 0.0 : right);
  } else if (name == "ramp") {
    p.kind_ = Kind::kRamp;
    p.flows_ = {uniform_flows(kLowFlow_vph * k, right), uniform_flows(kHighFlow_vph * k, right)};
    p.ramp_s_ = cfg.ramp_duration_s;
    p.max_vph_ = p.flows_[1];
  } else {
    try {
      p = from_csv_table(read_csv(name));
    } catch (const ConfigError&) {
      throw;
    } catch (const Error& e) {
      throw ConfigError("", "demand.profile", e.what());
    }
    for (auto& f : p.flows_)
      for (double& x : f) x *= k;
    for (double& x : p.max_vph_) x *= k;
  }
  p.name_ = name;
  return p;
}

DemandProfile DemandProfile::from_csv_table(const CsvTable& t) {
  const std::string& name = t.path;
  DemandProfile p;
  {
    const int tc = t.column("time_s");
    if (tc < 0) {
      std::string columns;
      for (const auto& h : t.header) columns += (columns.empty() ? "" : ",") + h;
      throw InputError(name + ":" + std::to_string(t.header_line) +
                       ": missing column 'time_s'; the header is '" + columns +
                       "', expected time_s and veh/h columns such as S_GS, W_GL");
    }
    std::vector<int> movement_of_col(t.header.size(), -1);
    for (std::size_t c = 0; c < t.header.size(); ++c) {
      if (static_cast<int>(c) == tc) continue;
      movement_of_col[c] = parse_movement(t.header[c]);
      if (movement_of_col[c] < 0)
        throw InputError(name + ": unknown column '" + t.header[c] +
                         "'; movements are N_GS, N_GL, E_GS, E_GL, S_GS, S_GL, W_GS, W_GL, N_GR, "
                         "E_GR, S_GR, W_GR");
      // Movement names ignore case and take '-' for '_': "s_gs" and "S-GS" are one column.
      for (std::size_t d = 0; d < c; ++d)
        if (movement_of_col[d] == movement_of_col[c])
          throw InputError(name + ":" + std::to_string(t.header_line) + ": columns '" +
                           t.header[d] + "' and '" + t.header[c] + "' both give movement " +
                           movement_name(movement_of_col[c]) + "; give each movement once");
    }
    if (t.rows.empty()) throw InputError(name + ": no rows");
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      const double time = parse_csv_number(t, r, tc);
      if (r == 0 && time != 0.0)
        throw InputError(name + ":" + std::to_string(t.row_lines[r]) +
                         ": the first row must start at time_s = 0");
      if (r > 0 && time <= p.times_.back())
        throw InputError(name + ":" + std::to_string(t.row_lines[r]) + ": time_s must increase");
      std::array<double, kNumMovements> f{};
      for (std::size_t c = 0; c < t.header.size(); ++c) {
        if (movement_of_col[c] < 0) continue;
        const double v = parse_csv_number(t, r, static_cast<int>(c));
        if (v < 0 || v > 3600)
          throw InputError(name + ":" + std::to_string(t.row_lines[r]) + ": column '" +
                           t.header[c] + "': flow " + std::to_string(v) +
                           " is outside [0, 3600] veh/h");
        f[movement_of_col[c]] = v;
      }
      p.times_.push_back(time);
      p.flows_.push_back(f);
    }
    p.max_vph_ = {};
    for (const auto& f : p.flows_)
      for (int m = 0; m < kNumMovements; ++m) p.max_vph_[m] = std::max(p.max_vph_[m], f[m]);
  }
  return p;
}

double DemandProfile::rate_vph(MovementId m, double t) const {
  if (kind_ == Kind::kRamp) {
    const double u = std::clamp(t / ramp_s_, 0.0, 1.0);
    return flows_[0][m] + u * (flows_[1][m] - flows_[0][m]);
  }
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  const std::size_t i =
      it == times_.begin() ? 0 : static_cast<std::size_t>(it - times_.begin()) - 1;
  return flows_[i][m];
}

double DemandProfile::segment_end_s(double t) const {
  if (kind_ != Kind::kPiecewise) return std::numeric_limits<double>::infinity();
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  return it == times_.end() ? std::numeric_limits<double>::infinity() : *it;
}

double DemandProfile::mean_total_vph(double horizon_s) const {
  const int n = 1000;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double t = (i + 0.5) * horizon_s / n;
    for (int m = 0; m < kNumMovements; ++m) sum += rate_vph(m, t);
  }
  return sum / n;
}

DemandGenerator::DemandGenerator(const DemandProfile* profile, std::uint64_t seed)
    : profile_(profile) {
  for (int m = 0; m < kNumMovements; ++m) {
    rng_[m] = Rng(seed, 100 + m);
    next_s_[m] = 0.0;
    draw_next(m);
  }
  earliest_s_ = *std::min_element(next_s_.begin(), next_s_.end());
}

void DemandGenerator::resample_after(double now_s, std::uint64_t seed) {
  for (int m = 0; m < kNumMovements; ++m) {
    rng_[m] = Rng(seed, 100 + m);
    next_s_[m] = now_s;
    draw_next(m);
  }
  earliest_s_ = *std::min_element(next_s_.begin(), next_s_.end());
}

DemandProfile DemandProfile::entering_from(const std::array<bool, kNumApproaches>& boundary) const {
  DemandProfile p = *this;
  for (MovementId m = 0; m < kNumMovements; ++m) {
    if (boundary[static_cast<int>(movement_of(m).approach)]) continue;
    for (auto& row : p.flows_) row[m] = 0.0;
    p.max_vph_[m] = 0.0;
  }
  return p;
}

void DemandGenerator::draw_next(MovementId m) {
  const double lmax = profile_->max_rate_vph(m) / units::kSecondsPerHour;
  if (lmax <= 0) {
    next_s_[m] = std::numeric_limits<double>::infinity();
    return;
  }
  double t = next_s_[m];
  if (profile_->piecewise()) {
    // Row by row at the row's own rate; a draw past the row's end restarts at the next row
    // (the process is memoryless), so a row of zero or tiny flow costs one draw, not millions
    // of rejected candidates. With one row this is the same draw as thinning at the maximum.
    for (;;) {
      const double rate = profile_->rate_vph(m, t) / units::kSecondsPerHour;
      const double end = profile_->segment_end_s(t);
      if (rate > 0) {
        const double next = t + rng_[m].exponential() / rate;
        if (next < end) {
          next_s_[m] = next;
          return;
        }
      }
      if (!std::isfinite(end)) {
        next_s_[m] = std::numeric_limits<double>::infinity();
        return;
      }
      t = end;
    }
  }
  // Ramp: thinning, candidates at the maximum rate, each kept with probability rate(t) / max.
  for (;;) {
    t += rng_[m].exponential() / lmax;
    const double keep = profile_->rate_vph(m, t) / units::kSecondsPerHour / lmax;
    if (keep >= 1.0 || rng_[m].uniform() < keep) break;
  }
  next_s_[m] = t;
}

void DemandGenerator::generate(double until_s, std::vector<Arrival>& out) {
  if (until_s < earliest_s_) return;  // most sub-steps: nothing due
  const std::size_t first = out.size();
  for (int m = 0; m < kNumMovements; ++m)
    while (next_s_[m] <= until_s) {
      out.push_back({next_s_[m], m});
      draw_next(m);
    }
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
            [](const Arrival& a, const Arrival& b) {
              return a.time_s < b.time_s || (a.time_s == b.time_s && a.movement < b.movement);
            });
  earliest_s_ = *std::min_element(next_s_.begin(), next_s_.end());
}

}  // namespace sacrwb::sim
