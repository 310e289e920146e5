// Traffic demand (docs/simulator.md): Poisson arrivals per movement at the upstream end of
// its approach, with constant presets (low 75, medium 150, high 300 veh/h per controlled
// movement), a linear ramp from low to high, or piecewise-constant flows from a CSV file.
// Time-varying rates are sampled by thinning, so every profile is an exact Poisson process.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "sacrwb/core/csv.h"
#include "sacrwb/core/rng.h"
#include "sacrwb/sim/config.h"
#include "sacrwb/sim/layout.h"

namespace sacrwb::sim {

inline constexpr double kLowFlow_vph = 75.0;
inline constexpr double kMediumFlow_vph = 150.0;
inline constexpr double kHighFlow_vph = 300.0;

// Flow per movement as a function of time.
class DemandProfile {
 public:
  // Builds the profile named by cfg.profile: a preset name or the path of a CSV file.
  static DemandProfile from_config(const DemandConfig& cfg);
  static DemandProfile constant(double controlled_vph, double right_vph = 0.0);
  // A constant flow of its own on every movement, veh/h.
  static DemandProfile per_movement(const std::array<double, kNumMovements>& vph);
  // The profile of a demand CSV already read (docs/adding-a-scenario.md); throws Error naming
  // the table's file, line and column.
  static DemandProfile from_csv_table(const CsvTable& table);

  // The same profile with no flow on the approaches that are not `boundary` (a network's inner
  // approaches take only the vehicles handed over by a neighbour).
  DemandProfile entering_from(const std::array<bool, kNumApproaches>& boundary) const;

  double rate_vph(MovementId m, double t_s) const;
  double max_rate_vph(MovementId m) const { return max_vph_[m]; }
  // Mean total flow over [0, horizon_s], veh/h (for throughput targets).
  double mean_total_vph(double horizon_s) const;
  const std::string& name() const { return name_; }
  // Piecewise-constant profiles (presets, CSV): the time the row holding t_s ends (the next
  // row's start, or infinity). Ramps change continuously: infinity.
  bool piecewise() const { return kind_ == Kind::kPiecewise; }
  double segment_end_s(double t_s) const;

 private:
  enum class Kind { kPiecewise, kRamp };
  Kind kind_ = Kind::kPiecewise;
  std::string name_;
  // Piecewise constant: rows of (start time, flow per movement).
  std::vector<double> times_;
  std::vector<std::array<double, kNumMovements>> flows_;
  // Ramp: from flows_[0] to flows_[1] over ramp_s_.
  double ramp_s_ = 1.0;
  std::array<double, kNumMovements> max_vph_{};
};

// The arrival process of one world; plain data so snapshots copy it.
class DemandGenerator {
 public:
  DemandGenerator() = default;
  DemandGenerator(const DemandProfile* profile, std::uint64_t seed);

  struct Arrival {
    double time_s;
    MovementId movement;
  };
  // Appends the arrivals scheduled in [.., until_s] in time order.
  void generate(double until_s, std::vector<Arrival>& out);
  // Replaces every arrival after now_s by a fresh draw from streams seeded with `seed`: the
  // same process (Poisson is memoryless), another future. Arrivals up to now_s are untouched.
  void resample_after(double now_s, std::uint64_t seed);

 private:
  void draw_next(MovementId m);
  const DemandProfile* profile_ = nullptr;
  std::array<Rng, kNumMovements> rng_{};
  std::array<double, kNumMovements> next_s_{};
  double earliest_s_ = 0;  // the smallest of next_s_
};

}  // namespace sacrwb::sim
